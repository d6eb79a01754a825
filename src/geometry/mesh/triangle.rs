//! The watertight ray–triangle test and the ray prepared for it ([`RayTx`], which the BVH's box
//! test shares): the numerics that keep a ray from slipping through a closed mesh.

use glam::DVec3;

use super::TriMesh;
use crate::geometry::ray::Ray;

/// A ray prepared for box and triangle tests.
pub(super) struct RayTx {
    pub(super) org: DVec3,
    pub(super) dir: DVec3,
    pub(super) inv: DVec3,
    /// The ray does not move along this axis (zero, or too small to invert).
    pub(super) parallel: [bool; 3],
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f64,
    sy: f64,
    sz: f64,
}

impl RayTx {
    pub(super) fn new(ray: &Ray) -> Option<Self> {
        let (org, dir) = (ray.origin, ray.dir);
        if !org.is_finite() || !dir.is_finite() || dir == DVec3::ZERO {
            return None;
        }
        let abs = dir.abs();
        let kz = if abs.x >= abs.y && abs.x >= abs.z {
            0
        } else if abs.y >= abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the projected triangle: swap when looking down −kz.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let inv = DVec3::ONE / dir;
        Some(Self {
            org,
            dir,
            inv,
            parallel: [!inv.x.is_finite(), !inv.y.is_finite(), !inv.z.is_finite()],
            kx,
            ky,
            kz,
            sx: dir[kx] / dir[kz],
            sy: dir[ky] / dir[kz],
            sz: 1.0 / dir[kz],
        })
    }
}

impl TriMesh {
    /// Woop, Benthin & Wald 2013 (JCGT 2(1)): shear the triangle into the ray's frame, whose
    /// axes are permuted so that the ray runs along the largest component of its direction,
    /// and evaluate the three 2-D edge functions there. An edge shared by two triangles gets
    /// the same function (up to sign) in both, computed from the same rounded numbers, so a
    /// ray through the edge is inside at least one of them: watertight. A zero edge function
    /// counts as inside; differing signs are a miss; a zero determinant (the ray lies in the
    /// triangle's plane) is a miss. The paper recomputes zero edge functions in double
    /// precision; this code is in double precision throughout.
    pub(super) fn hit_triangle(&self, tx: &RayTx, tri: usize) -> Option<(f64, f64, f64)> {
        let [i0, i1, i2] = self.tris[tri];
        let a = self.positions[i0] - tx.org;
        let b = self.positions[i1] - tx.org;
        let c = self.positions[i2] - tx.org;
        let (kx, ky, kz) = (tx.kx, tx.ky, tx.kz);
        let ax = a[kx] - tx.sx * a[kz];
        let ay = a[ky] - tx.sy * a[kz];
        let bx = b[kx] - tx.sx * b[kz];
        let by = b[ky] - tx.sy * b[kz];
        let cx = c[kx] - tx.sx * c[kz];
        let cy = c[ky] - tx.sy * c[kz];
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let az = tx.sz * a[kz];
        let bz = tx.sz * b[kz];
        let cz = tx.sz * c[kz];
        let t = (u * az + v * bz + w * cz) / det;
        Some((t, v / det, w / det))
    }
}
