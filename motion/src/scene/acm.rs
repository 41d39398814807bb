//! The allowed-collision matrix: adjacent links by default, user entries, and the
//! never-colliding pairs found by sampling (as MoveIt's setup assistant does).
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::error::SceneError;
use super::placed::Frame;
use super::query::pair_collides;
use super::robot::Posed;
use super::{Body, Key, Scene, World, ordered};

impl Scene {
    /// Whether the pair `a`, `b` is excluded from checking: the allowed-collision matrix, and
    /// held objects and the links they may touch.
    pub fn is_collision_allowed(&self, a: &Body, b: &Body) -> Result<bool, SceneError> {
        Ok(self.allowed(self.key(a)?, self.key(b)?))
    }
}

impl World {
    /// Allows the pair `a`, `b` to collide: it is no longer checked.
    pub fn allow_collision(&mut self, a: &Body, b: &Body) -> Result<(), SceneError> {
        let (ka, kb) = (self.key(a)?, self.key(b)?);
        self.acm.insert(ordered(ka, kb));
        self.refresh_self_pairs();
        Ok(())
    }

    /// Checks the pair `a`, `b` again (also removes a default entry, e.g. adjacent links).
    pub fn forbid_collision(&mut self, a: &Body, b: &Body) -> Result<(), SceneError> {
        let (ka, kb) = (self.key(a)?, self.key(b)?);
        self.acm.remove(&ordered(ka, kb));
        self.refresh_self_pairs();
        Ok(())
    }

    /// Whether the allowed-collision matrix excludes the pair `a`, `b`.
    pub fn is_collision_allowed(&self, a: &Body, b: &Body) -> Result<bool, SceneError> {
        let (ka, kb) = (self.key(a)?, self.key(b)?);
        Ok(ka == kb || self.acm.contains(&ordered(ka, kb)))
    }

    /// Link pairs of robot `robot` that the matrix does not exclude and that never overlap in `samples` random configurations drawn uniformly
    /// within the joint bounds ([`World::joint_bounds`]) from a generator seeded with `seed`.
    /// Only links with collision shapes are paired; the environment is ignored. The pairs are
    /// sorted by name; pass them to [`World::allow_collision`] to skip them in queries. The
    /// same seed gives the same pairs.
    pub fn never_colliding_pairs(
        &self,
        robot: &str,
        samples: usize,
        seed: u64,
    ) -> Result<Vec<(String, String)>, SceneError> {
        if samples == 0 {
            return Err(SceneError::InvalidArgument(
                "never_colliding_pairs needs at least one sample".into(),
            ));
        }
        let r = self.robot_index(robot)?;
        let rb = &self.robots[r];
        let ru = r as u32;
        let with_shapes: Vec<usize> = (0..rb.links.len())
            .filter(|&l| rb.shapes.iter().any(|s| s.link == l))
            .collect();
        let mut candidates: Vec<(usize, usize)> = Vec::new();
        for (i, &a) in with_shapes.iter().enumerate() {
            for &b in &with_shapes[i + 1..] {
                let (ka, kb) = (Key::Link(ru, a as u32), Key::Link(ru, b as u32));
                if ka != kb && !self.acm.contains(&ordered(ka, kb)) {
                    candidates.push((a, b));
                }
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut q = vec![0.0; rb.dof()];
        let mut posed = Posed::default();
        for _ in 0..samples {
            if candidates.is_empty() {
                break;
            }
            for (v, (lo, hi)) in q.iter_mut().zip(&rb.bounds) {
                *v = rng.random_range(*lo..=*hi);
            }
            rb.pose(&Frame::identity(), &q, &mut posed);
            candidates.retain(|&(a, b)| {
                !rb.shapes.iter().zip(&posed.shapes).any(|(sa, pa)| {
                    sa.link == a
                        && rb.shapes.iter().zip(&posed.shapes).any(|(sb, pb)| {
                            sb.link == b
                                && pair_collides(
                                    (sa.shape.as_ref(), &pa.0, &pa.1),
                                    (sb.shape.as_ref(), &pb.0, &pb.1),
                                    0.0,
                                )
                        })
                })
            });
        }
        let mut out: Vec<(String, String)> = candidates
            .into_iter()
            .map(|(a, b)| {
                let (na, nb) = (rb.links[a].name.clone(), rb.links[b].name.clone());
                if na <= nb { (na, nb) } else { (nb, na) }
            })
            .collect();
        out.sort();
        Ok(out)
    }
}
