//! Checks of the CLI's numeric flags: a zero, negative, NaN, infinite or overflowing value is
//! rejected before anything is loaded, with exit 2 and a message naming the flag — by clap
//! while it reads the command line for the parsers here and the ranged ones ("invalid value
//! 'X' for '--flag <FLAG>': ..."), or first thing in the subcommand, in one line.

/// Checks a number of seconds given to `flag` (`--time-limit`): positive and finite. Checked
/// first thing in a subcommand (one line naming the flag, exit 2, before anything is loaded).
pub fn check_seconds(flag: &str, value: Option<f64>) -> anyhow::Result<()> {
    match value {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            anyhow::bail!("{flag}: `{t}` is not a number of seconds (one above 0, finite)")
        }
        _ => Ok(()),
    }
}

/// Most dimensions `relay planners --dim` constructs planners for (OMPL allocates per
/// dimension for every planner it lists).
pub const MAX_DIM: usize = 1000;

/// A dimension in `1..=MAX_DIM` (`relay planners --dim`).
pub fn dimension(s: &str) -> Result<usize, String> {
    let v: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    if (1..=MAX_DIM).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be 1 to {MAX_DIM}, not {v}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_must_be_positive_and_finite() {
        assert!(check_seconds("--time-limit", Some(0.25)).is_ok());
        assert!(check_seconds("--time-limit", None).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = check_seconds("--time-limit", Some(bad)).unwrap_err();
            assert!(e.to_string().starts_with("--time-limit: "), "{e}");
        }
    }

    #[test]
    fn dimensions_are_bounded() {
        assert_eq!(dimension("7"), Ok(7));
        assert_eq!(dimension("1000"), Ok(1000));
        for bad in ["0", "-1", "1001", "18446744073709551616", "nan"] {
            assert!(dimension(bad).is_err(), "{bad}");
        }
    }
}
