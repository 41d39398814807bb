//! The binary file format of reachability maps, version 1: magic bytes, version, payload
//! length, payload, CRC-32. The layout is documented on [`ReachabilityMap::to_bytes`].

use crate::error::MapFileError;

use super::{NO_WITNESS, ReachabilityMap, Voxel, Witness};

/// The first eight bytes of every map file.
pub(crate) const MAGIC: &[u8; 8] = b"RELAYRCH";
/// The version this build writes and reads.
pub(crate) const VERSION: u32 = 1;
const HEADER: usize = 20;
const MAX_NAME: usize = 4096;
/// A joint count beyond any real chain: guards the record size against garbage.
const MAX_DOF: usize = 1024;

/// CRC-32 (IEEE, reflected, polynomial 0xEDB88320), table built at compile time.
const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

pub(crate) fn crc32(bytes: &[u8]) -> u32 {
    !bytes.iter().fold(!0u32, |c, &b| {
        CRC_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8)
    })
}

fn too_big(what: &str, value: usize) -> MapFileError {
    MapFileError::Invalid {
        what: what.to_owned(),
        reason: format!("{value} does not fit in the format's 32 bits"),
    }
}

fn u32_of(what: &str, value: usize) -> Result<u32, MapFileError> {
    u32::try_from(value)
        .ok()
        .filter(|&v| v != NO_WITNESS)
        .ok_or_else(|| too_big(what, value))
}

struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn name(&mut self, what: &str, s: &str) -> Result<(), MapFileError> {
        if s.len() > MAX_NAME {
            return Err(MapFileError::Invalid {
                what: what.to_owned(),
                reason: format!("{} bytes, at most {MAX_NAME} are stored", s.len()),
            });
        }
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
        Ok(())
    }
}

/// Reads the payload, with every read checked against its end.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    end: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], MapFileError> {
        match self.pos.checked_add(n) {
            Some(next) if next <= self.end => {
                let s = &self.bytes[self.pos..next];
                self.pos = next;
                Ok(s)
            }
            _ => Err(MapFileError::Truncated {
                what,
                offset: self.pos,
                needed: n,
                len: self.end,
            }),
        }
    }
    fn u32(&mut self, what: &'static str) -> Result<u32, MapFileError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn f64(&mut self, what: &'static str) -> Result<f64, MapFileError> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }
    fn name(&mut self, what: &'static str) -> Result<String, MapFileError> {
        let len = self.u32(what)? as usize;
        if len > MAX_NAME {
            return Err(MapFileError::Invalid {
                what: what.to_owned(),
                reason: format!("length {len} > {MAX_NAME}"),
            });
        }
        let b = self.take(len, what)?;
        String::from_utf8(b.to_vec()).map_err(|e| MapFileError::Invalid {
            what: what.to_owned(),
            reason: format!("not UTF-8: {e}"),
        })
    }
    fn remaining(&self) -> usize {
        self.end - self.pos
    }
}

impl ReachabilityMap {
    /// The map in the binary format (version 1; about 76 bytes per reachable voxel of a
    /// 7-joint arm, nothing for empty voxels):
    ///
    /// | offset | size | field |
    /// |---|---|---|
    /// | 0 | 8 | magic bytes `RELAYRCH` |
    /// | 8 | 4 | format version, u32 (1) |
    /// | 12 | 8 | payload length `L` in bytes, u64 |
    /// | 20 | `L` | payload |
    /// | 20 + `L` | 4 | CRC-32 (IEEE, as zlib's `crc32`) of the payload, u32 |
    ///
    /// Little-endian. The payload: base and tip link names (each a u32 byte length ≤ 4096,
    /// then UTF-8); the joint count (u32); voxel edge (f64); grid minimum corner (3 × f64);
    /// voxels per axis (3 × u32); directions and rolls (2 × u32); the estimated reach radius
    /// (f64); the reach bound's centre (3 × f64) and radius (f64); the number `N` of non-empty
    /// voxels (u32); then `N` records in increasing voxel order: voxel index (u32), reachable
    /// orientations (u32), manipulability (f64), the witness's orientation (u32,
    /// `0xFFFF_FFFF` for none) and, with a witness, its joint values (joint count × f64).
    pub fn to_bytes(&self) -> Result<Vec<u8>, MapFileError> {
        let mut w = Writer(Vec::new());
        w.name("base link name", &self.base)?;
        w.name("tip link name", &self.tip)?;
        w.u32(u32_of("joint count", self.dof)?);
        w.f64(self.voxel_size);
        for v in self.origin {
            w.f64(v);
        }
        for n in self.dims {
            w.u32(u32_of("dimension", n)?);
        }
        w.u32(u32_of("directions", self.directions)?);
        w.u32(u32_of("rolls", self.rolls)?);
        w.f64(self.reach_radius);
        for v in self.bound_centre {
            w.f64(v);
        }
        w.f64(self.bound_radius);
        let empty = Voxel::default();
        let filled: Vec<(usize, &Voxel)> = self
            .voxels
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != empty)
            .collect();
        w.u32(u32_of("voxel count", filled.len())?);
        for (i, v) in filled {
            w.u32(u32_of("voxel index", i)?);
            w.u32(v.reachable_orientations);
            w.f64(v.manipulability);
            match &v.witness {
                None => w.u32(NO_WITNESS),
                Some(witness) => {
                    w.u32(u32_of("witness orientation", witness.orientation)?);
                    if witness.q.len() != self.dof {
                        return Err(MapFileError::Invalid {
                            what: format!("voxel {i} witness"),
                            reason: format!(
                                "{} joint values for {} joints",
                                witness.q.len(),
                                self.dof
                            ),
                        });
                    }
                    for &x in &witness.q {
                        w.f64(x);
                    }
                }
            }
        }
        let payload = w.0;
        let mut out = Vec::with_capacity(HEADER + payload.len() + 4);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        out.extend_from_slice(&crc32(&payload).to_le_bytes());
        Ok(out)
    }

    /// Reads a map from the binary format ([`ReachabilityMap::to_bytes`]), checking, in this
    /// order, the magic bytes, the version, the length, the checksum, then every field (the
    /// same checks as [`ReachabilityMap::load_json`]: finite numbers, counts within range, one
    /// witness of the right length exactly for each reachable voxel).
    pub fn from_bytes(bytes: &[u8]) -> Result<ReachabilityMap, MapFileError> {
        let len = bytes.len();
        let head = &bytes[..len.min(MAGIC.len())];
        if head != &MAGIC[..head.len()] {
            return Err(MapFileError::BadMagic {
                found: head.to_vec(),
            });
        }
        let mut header = Reader {
            bytes,
            pos: 0,
            end: len,
        };
        header.take(MAGIC.len(), "magic bytes")?;
        let version = header.u32("format version")?;
        if version != VERSION {
            return Err(MapFileError::UnsupportedVersion {
                found: version,
                supported: VERSION,
            });
        }
        let declared = {
            let b = header.take(8, "payload length")?;
            let mut a = [0u8; 8];
            a.copy_from_slice(b);
            u64::from_le_bytes(a)
        };
        let needed = usize::try_from(declared)
            .ok()
            .and_then(|d| d.checked_add(4))
            .unwrap_or(usize::MAX);
        if len - HEADER < needed {
            return Err(MapFileError::Truncated {
                what: "payload and checksum",
                offset: HEADER,
                needed,
                len,
            });
        }
        if len - HEADER > needed {
            return Err(MapFileError::Length(format!(
                "the header declares {declared} payload bytes, so the file should have {} \
                 bytes, but it has {len}",
                HEADER + needed
            )));
        }
        let end = HEADER + needed - 4;
        let payload = &bytes[HEADER..end];
        let stored =
            u32::from_le_bytes([bytes[end], bytes[end + 1], bytes[end + 2], bytes[end + 3]]);
        let computed = crc32(payload);
        if stored != computed {
            return Err(MapFileError::Checksum { stored, computed });
        }
        let mut r = Reader {
            bytes,
            pos: HEADER,
            end,
        };
        let base = r.name("base link name")?;
        let tip = r.name("tip link name")?;
        let dof = r.u32("joint count")? as usize;
        if dof > MAX_DOF {
            return Err(MapFileError::Invalid {
                what: "joint count".into(),
                reason: format!("{dof} > {MAX_DOF}"),
            });
        }
        let voxel_size = r.f64("voxel size")?;
        let mut origin = [0.0; 3];
        for v in &mut origin {
            *v = r.f64("grid origin")?;
        }
        let mut dims = [0usize; 3];
        for n in &mut dims {
            *n = r.u32("dimensions")? as usize;
        }
        let total = dims
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .filter(|&t| t < NO_WITNESS as usize)
            .ok_or_else(|| MapFileError::Invalid {
                what: "dimensions".into(),
                reason: format!("{dims:?} is more than 2^32 - 1 voxels"),
            })?;
        let directions = r.u32("directions")? as usize;
        let rolls = r.u32("rolls")? as usize;
        let reach_radius = r.f64("reach radius")?;
        let mut bound_centre = [0.0; 3];
        for v in &mut bound_centre {
            *v = r.f64("reach-bound centre")?;
        }
        let bound_radius = r.f64("reach-bound radius")?;
        let filled = r.u32("voxel count")? as usize;
        // The smallest record has 20 bytes: a garbage count fails here, before any allocation.
        if filled > total || filled.saturating_mul(20) > r.remaining() {
            return Err(MapFileError::Invalid {
                what: "voxel count".into(),
                reason: format!(
                    "{filled} records in {} bytes for a grid of {total} voxels",
                    r.remaining()
                ),
            });
        }
        let mut voxels = vec![Voxel::default(); total];
        let mut previous: Option<usize> = None;
        for _ in 0..filled {
            let record_at = r.pos;
            let index = r.u32("voxel index")? as usize;
            if index >= total || previous.is_some_and(|p| index <= p) {
                return Err(MapFileError::Invalid {
                    what: format!("voxel record at offset {record_at}"),
                    reason: format!("index {index} is out of order or beyond the {total} voxels"),
                });
            }
            previous = Some(index);
            let reachable_orientations = r.u32("reachable orientations")?;
            let manipulability = r.f64("manipulability")?;
            let orientation = r.u32("witness orientation")?;
            let witness = if orientation == NO_WITNESS {
                None
            } else {
                let mut q = Vec::with_capacity(dof);
                for _ in 0..dof {
                    q.push(r.f64("witness joint value")?);
                }
                Some(Witness {
                    orientation: orientation as usize,
                    q,
                })
            };
            voxels[index] = Voxel {
                reachable_orientations,
                manipulability,
                witness,
            };
        }
        if r.remaining() != 0 {
            return Err(MapFileError::Length(format!(
                "{} bytes follow the last voxel record at offset {}",
                r.remaining(),
                r.pos
            )));
        }
        let map = ReachabilityMap {
            base,
            tip,
            dof,
            voxel_size,
            origin,
            dims,
            directions,
            rolls,
            reach_radius,
            bound_centre,
            bound_radius,
            voxels,
        };
        map.validate()?;
        Ok(map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_standard_check_value() {
        // The CRC-32/ISO-HDLC check value of "123456789".
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    fn small_map() -> ReachabilityMap {
        let mut voxels = vec![Voxel::default(); 2 * 3 * 4];
        voxels[5] = Voxel {
            reachable_orientations: 2,
            manipulability: 0.25,
            witness: Some(Witness {
                orientation: 1,
                q: vec![0.5, -1.0],
            }),
        };
        voxels[23] = Voxel {
            reachable_orientations: 1,
            manipulability: 0.0,
            witness: Some(Witness {
                orientation: 2,
                q: vec![3.0, 0.0],
            }),
        };
        ReachabilityMap {
            base: "base".into(),
            tip: "tip".into(),
            dof: 2,
            voxel_size: 0.5,
            origin: [-0.5, -0.75, -1.0],
            dims: [2, 3, 4],
            directions: 3,
            rolls: 1,
            reach_radius: 0.9,
            bound_centre: [0.0, 0.0, 0.1],
            bound_radius: 1.0,
            voxels,
        }
    }

    /// The bytes with the payload checksum recomputed (a corruption the CRC cannot see).
    fn resealed(mut bytes: Vec<u8>) -> Vec<u8> {
        let end = bytes.len() - 4;
        let crc = crc32(&bytes[HEADER..end]);
        bytes[end..].copy_from_slice(&crc.to_le_bytes());
        bytes
    }

    #[test]
    fn round_trip_and_layout() {
        let map = small_map();
        let bytes = map.to_bytes().unwrap();
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 1);
        let payload = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        assert_eq!(bytes.len(), HEADER + payload + 4);
        // Names 4+4 and 4+3 bytes, 4 + 8 + 24 + 12 + 8 + 8 + 24 + 8 = 96 header fields,
        // count 4, two records of 20 + 16 bytes.
        assert_eq!(payload, 8 + 7 + 96 + 4 + 2 * 36);
        assert_eq!(ReachabilityMap::from_bytes(&bytes).unwrap(), map);
    }

    #[test]
    fn nan_and_impossible_values_are_rejected_even_with_a_valid_checksum() {
        let bytes = small_map().to_bytes().unwrap();
        // The voxel size sits after the names (8 + 7 bytes) and the joint count.
        let at = HEADER + 15 + 4;
        assert_eq!(
            f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()),
            0.5
        );
        for (value, what) in [(f64::NAN, "voxel size"), (-1.0, "voxel size")] {
            let mut b = bytes.clone();
            b[at..at + 8].copy_from_slice(&value.to_le_bytes());
            let err = ReachabilityMap::from_bytes(&resealed(b)).unwrap_err();
            assert!(
                matches!(&err, MapFileError::Invalid { what: w, .. } if w == what),
                "{err}"
            );
        }
        // The first record's manipulability: after the 115 bytes of header fields and count,
        // the record's index and orientation count.
        let m = bytes.len() - 4 - 2 * 36 + 8;
        assert_eq!(
            f64::from_le_bytes(bytes[m..m + 8].try_into().unwrap()),
            0.25
        );
        let mut b = bytes.clone();
        b[m..m + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        let err = ReachabilityMap::from_bytes(&resealed(b)).unwrap_err();
        assert!(err.to_string().contains("voxel 5 manipulability"), "{err}");
        // A witness joint value.
        let mut b = bytes.clone();
        let q = m + 8 + 4;
        b[q..q + 8].copy_from_slice(&f64::INFINITY.to_le_bytes());
        let err = ReachabilityMap::from_bytes(&resealed(b)).unwrap_err();
        assert!(err.to_string().contains("voxel 5 witness"), "{err}");
        // More reachable orientations than the map has.
        let mut b = bytes.clone();
        b[m - 4..m].copy_from_slice(&7u32.to_le_bytes());
        let err = ReachabilityMap::from_bytes(&resealed(b)).unwrap_err();
        assert!(err.to_string().contains("orientation count"), "{err}");
        // Records out of order: the second record's index set to the first's.
        let mut b = bytes.clone();
        let second = bytes.len() - 4 - 36;
        b[second..second + 4].copy_from_slice(&5u32.to_le_bytes());
        let err = ReachabilityMap::from_bytes(&resealed(b)).unwrap_err();
        assert!(err.to_string().contains("out of order"), "{err}");
        // A huge record count cannot make it allocate.
        let mut b = bytes.clone();
        let count = bytes.len() - 4 - 2 * 36 - 4;
        b[count..count + 4].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
        let err = ReachabilityMap::from_bytes(&resealed(b)).unwrap_err();
        assert!(err.to_string().contains("voxel count"), "{err}");
    }

    #[test]
    fn header_damage_is_named() {
        let bytes = small_map().to_bytes().unwrap();
        let mut b = bytes.clone();
        b[0] = b'X';
        assert!(matches!(
            ReachabilityMap::from_bytes(&b),
            Err(MapFileError::BadMagic { .. })
        ));
        let mut b = bytes.clone();
        b[8] = 2;
        assert!(matches!(
            ReachabilityMap::from_bytes(&b),
            Err(MapFileError::UnsupportedVersion {
                found: 2,
                supported: 1
            })
        ));
        let mut b = bytes.clone();
        b[40] ^= 0x10;
        assert!(matches!(
            ReachabilityMap::from_bytes(&b),
            Err(MapFileError::Checksum { .. })
        ));
        let mut b = bytes.clone();
        b.push(0);
        assert!(matches!(
            ReachabilityMap::from_bytes(&b),
            Err(MapFileError::Length(_))
        ));
        // Every truncation, from the empty file to one byte short.
        for cut in 0..bytes.len() {
            let err = ReachabilityMap::from_bytes(&bytes[..cut]).unwrap_err();
            assert!(
                matches!(err, MapFileError::Truncated { .. }),
                "cut {cut}: {err}"
            );
        }
        let json = b"{\"base\":\"x\"}";
        let err = ReachabilityMap::from_bytes(json).unwrap_err();
        assert!(err.to_string().contains("load_json"), "{err}");
    }
}
