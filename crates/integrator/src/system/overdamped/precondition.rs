//! The preconditioner of the overdamped scheme's conjugate gradients: per particle the 3x3
//! diagonal blocks of the Newton matrix `A` (translation, spin) and the cell's diagonal,
//! inverted (block Jacobi). A symmetric block Gauss-Seidel sweep over the pair network halves
//! the iterations but doubles their cost, sequential (`docs/performance.md`, "The adaptive
//! step and the balance tolerance"): not used.

use super::{CHUNK, OverdampedWork, System};
use nalgebra::Matrix3;
use rayon::prelude::*;
use softdyn_contact::ContactModel;

impl<M: ContactModel> System<M> {
    /// Block-Jacobi preconditioner: per particle the 3x3 blocks of `A` (translation, spin)
    /// and the cell's diagonal, inverted.
    pub(super) fn od_preconditioner(
        &self,
        od: &mut OverdampedWork,
        xi_c: f64,
        driven: [bool; 2],
        rotation: bool,
    ) {
        let n = self.particles.len();
        let inc = &self.incidence;
        let lin = &self.lin;
        let radius = &self.particles.radius;
        let (xi_v, xi_w) = (&od.xi_v, &od.xi_w);
        od.pre_v.resize(n, Matrix3::zeros());
        od.pre_w
            .resize(if rotation { n } else { 0 }, Matrix3::zeros());
        let invert = |m: Matrix3<f64>| {
            m.try_inverse().unwrap_or_else(|| {
                Matrix3::from_diagonal(&m.diagonal().map(|x| if x > 0.0 { 1.0 / x } else { 1.0 }))
            })
        };
        od.pre_v
            .par_iter_mut()
            .enumerate()
            .with_min_len(128)
            .for_each(|(p, out)| {
                let mut b = Matrix3::identity() * xi_v[p];
                for &e in inc.of(p) {
                    let lk = &lin[(e >> 1) as usize];
                    if lk.law.active {
                        let nn = lk.law.normal * lk.law.normal.transpose();
                        b += nn * lk.law.cn + (Matrix3::identity() - nn) * lk.law.ct;
                    }
                }
                *out = invert(b);
            });
        if rotation {
            od.pre_w
                .par_iter_mut()
                .enumerate()
                .with_min_len(128)
                .for_each(|(p, out)| {
                    let mut b = Matrix3::identity() * xi_w[p];
                    let r2 = radius[p] * radius[p];
                    for &e in inc.of(p) {
                        let lk = &lin[(e >> 1) as usize];
                        if lk.law.active {
                            let nn = lk.law.normal * lk.law.normal.transpose();
                            let perp = Matrix3::identity() - nn;
                            b += perp * (r2 * lk.law.ct + lk.law.croll) + nn * lk.law.ctwist;
                        }
                    }
                    *out = invert(b);
                });
        }
        let (mut cx, mut cy) = (xi_c, xi_c);
        for lk in lin.iter().filter(|l| l.law.active) {
            let ly2 = lk.ly * lk.ly;
            let (nx2, ny2) = (
                lk.law.normal.x * lk.law.normal.x,
                lk.law.normal.y * lk.law.normal.y,
            );
            cx += ly2 * (lk.law.cn * nx2 + lk.law.ct * (1.0 - nx2));
            cy += ly2 * (lk.law.cn * ny2 + lk.law.ct * (1.0 - ny2));
        }
        od.pre_c = [
            if driven[0] { 1.0 / cx } else { 0.0 },
            if driven[1] { 1.0 / cy } else { 0.0 },
        ];
    }

    /// `z = M^-1 r` (block Jacobi).
    pub(super) fn od_precondition(od: &mut OverdampedWork) {
        let OverdampedWork {
            r,
            z,
            pre_v,
            pre_w,
            pre_c,
            ..
        } = od;
        z.v.par_iter_mut()
            .zip(r.v.par_iter())
            .zip(pre_v.par_iter())
            .with_min_len(CHUNK)
            .for_each(|((z, r), m)| *z = m * r);
        z.w.par_iter_mut()
            .zip(r.w.par_iter())
            .zip(pre_w.par_iter())
            .with_min_len(CHUNK)
            .for_each(|((z, r), m)| *z = m * r);
        z.c = [pre_c[0] * r.c[0], pre_c[1] * r.c[1]];
    }
}
