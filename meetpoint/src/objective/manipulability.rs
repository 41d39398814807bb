//! Loss of manipulability of both arms, with its analytic gradient from the Jacobian.

use nalgebra::{DMatrix, Matrix6, Matrix6xX, Vector3};

use super::{Evaluation, Objective};

/// Below this Gram determinant an arm counts as singular (its term is clamped, no gradient).
const SINGULAR_DET: f64 = 1e-24;

/// `ln` of Yoshikawa's manipulability `sqrt(det G)` with `G = J Jᵀ` (dof ≥ 6) or `Jᵀ J`
/// (dof < 6, e.g. planar arms), and its gradient with respect to the joints, written into
/// `grad` when given.
///
/// The derivative of the Jacobian comes from its own columns (all joints revolute or
/// prismatic): with `ωᵢ` the angular and `vᵢ` the linear part of column i,
/// `∂vᵢ/∂q_k = ω_min(i,k) × v_max(i,k)` and `∂ωᵢ/∂q_k = ω_k × ωᵢ` for `k < i`, else 0. Then
/// `∂ ln sqrt(det G) / ∂q_k = Σ (A ∘ H_k)` with `A = G⁻¹ J` (or `J G⁻¹`).
pub(crate) fn log_manipulability(j: &Matrix6xX<f64>, grad: Option<&mut [f64]>) -> f64 {
    let n = j.ncols();
    if n >= 6 {
        return log_manipulability_wide(j, grad);
    }
    let jd = DMatrix::from_column_slice(6, n, j.as_slice());
    let wide = false;
    let gram = if wide {
        &jd * jd.transpose()
    } else {
        jd.transpose() * &jd
    };
    let Some(chol) = gram.clone().cholesky() else {
        if let Some(g) = grad {
            g.fill(0.0);
        }
        return 0.5 * SINGULAR_DET.ln();
    };
    let det = chol.determinant();
    if det.is_nan() || det <= SINGULAR_DET {
        if let Some(g) = grad {
            g.fill(0.0);
        }
        return 0.5 * SINGULAR_DET.ln();
    }
    if let Some(g) = grad {
        let inv = chol.inverse();
        let a = if wide { &inv * &jd } else { &jd * &inv };
        let col = |c: usize| -> (Vector3<f64>, Vector3<f64>) {
            (
                j.fixed_view::<3, 1>(0, c).into_owned(),
                j.fixed_view::<3, 1>(3, c).into_owned(),
            )
        };
        for (k, gk) in g.iter_mut().enumerate().take(n) {
            let mut s = 0.0;
            for i in 0..n {
                let (lo, hi) = (i.min(k), i.max(k));
                let hv = col(lo).1.cross(&col(hi).0);
                let hw = if k < i {
                    col(k).1.cross(&col(i).1)
                } else {
                    Vector3::zeros()
                };
                for r in 0..3 {
                    s += a[(r, i)] * hv[r] + a[(r + 3, i)] * hw[r];
                }
            }
            *gk = s;
        }
    }
    0.5 * det.ln()
}

/// [`log_manipulability`] for n ≥ 6 with fixed-size 6 × 6 algebra (no allocation for `G`).
fn log_manipulability_wide(j: &Matrix6xX<f64>, grad: Option<&mut [f64]>) -> f64 {
    let n = j.ncols();
    let mut gram = Matrix6::<f64>::zeros();
    for col in j.column_iter() {
        gram.ger(1.0, &col, &col, 1.0);
    }
    let singular = |grad: Option<&mut [f64]>| {
        if let Some(g) = grad {
            g.fill(0.0);
        }
        0.5 * SINGULAR_DET.ln()
    };
    let Some(chol) = gram.cholesky() else {
        return singular(grad);
    };
    let det = chol.determinant();
    if det.is_nan() || det <= SINGULAR_DET {
        return singular(grad);
    }
    if let Some(g) = grad {
        let a: Matrix6xX<f64> = chol.inverse() * j;
        for (k, gk) in g.iter_mut().enumerate().take(n) {
            let wk: Vector3<f64> = j.fixed_view::<3, 1>(3, k).into_owned();
            let mut s = 0.0;
            for i in 0..n {
                let (lo, hi) = (i.min(k), i.max(k));
                let w_lo: Vector3<f64> = j.fixed_view::<3, 1>(3, lo).into_owned();
                let v_hi: Vector3<f64> = j.fixed_view::<3, 1>(0, hi).into_owned();
                let hv = w_lo.cross(&v_hi);
                s += a.fixed_view::<3, 1>(0, i).dot(&hv);
                if k < i {
                    let wi: Vector3<f64> = j.fixed_view::<3, 1>(3, i).into_owned();
                    s += a.fixed_view::<3, 1>(3, i).dot(&wk.cross(&wi));
                }
            }
            *gk = s;
        }
    }
    0.5 * det.ln()
}

/// Yoshikawa's manipulability `sqrt(det G)` of a 6 × n Jacobian, `G = J Jᵀ` for n ≥ 6 and
/// `Jᵀ J` otherwise (0 below a determinant of 1e-24). [`MeetPoint::manipulability`] is this
/// measure of each arm's tool Jacobian ([`Arm::tool_jacobian`]).
///
/// [`MeetPoint::manipulability`]: crate::MeetPoint::manipulability
/// [`Arm::tool_jacobian`]: crate::Arm::tool_jacobian
pub fn manipulability(jacobian: &Matrix6xX<f64>) -> f64 {
    let l = log_manipulability(jacobian, None);
    if l <= 0.5 * SINGULAR_DET.ln() {
        0.0
    } else {
        l.exp()
    }
}

/// `−weight · (ln w_giver + ln w_taker)`.
pub(crate) struct ManipulabilityLoss {
    pub weight: f64,
}

impl Objective for ManipulabilityLoss {
    fn add(&self, eval: &Evaluation, grad: Option<&mut [f64]>) -> f64 {
        let n1 = eval.n1;
        match grad {
            Some(g) => {
                let mut g1 = vec![0.0; n1];
                let mut g2 = vec![0.0; g.len() - n1];
                let v = log_manipulability(&eval.giver_jacobian, Some(&mut g1))
                    + log_manipulability(&eval.taker_jacobian, Some(&mut g2));
                for (gi, d) in g.iter_mut().zip(g1.iter().chain(&g2)) {
                    *gi -= self.weight * d;
                }
                -self.weight * v
            }
            None => {
                -self.weight
                    * (log_manipulability(&eval.giver_jacobian, None)
                        + log_manipulability(&eval.taker_jacobian, None))
            }
        }
    }
}
