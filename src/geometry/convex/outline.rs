//! Facet outlines of a convex solid: each facet's plane clipped by the other half-spaces.

use glam::DVec3;

use super::FacetPlane;

/// Each facet's outline: a square of half-size `half` in its plane clipped by every other
/// half-space. The planes whose normals are nearest the facet's own clip first, because on a
/// faceted design they are the ones that bound it: the outline shrinks at once to about its
/// final few vertices, and every other plane is then tested against the outline's bounding
/// sphere in O(1), clipping only if it reaches it. Clipping in file order instead lets a facet
/// first be cut by a whole ring of facets on another tier (a conic section of up to a ring's
/// count of vertices), which made the build cost grow as the cube of the facet count.
pub(super) fn facet_polygons(planes: &[FacetPlane], half: f64) -> Vec<Vec<DVec3>> {
    use rayon::prelude::*;
    (0..planes.len())
        .into_par_iter()
        .map(|i| facet_polygon(planes, i, half))
        .collect()
}

/// How many of the nearest planes clip a facet's square before the bounding-sphere test:
/// a brilliant's facet has 3–8 neighbours, a dense design's up to about a dozen.
const NEAREST: usize = 16;

fn facet_polygon(planes: &[FacetPlane], i: usize, half: f64) -> Vec<DVec3> {
    let p = &planes[i];
    let mut poly = square_in_plane(p, half);
    let mut near: Vec<(f64, usize)> = planes
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != i)
        .map(|(j, q)| (p.normal.dot(q.normal), j))
        .collect();
    let k = NEAREST.min(near.len());
    if k < near.len() {
        near.select_nth_unstable_by(k, |a, b| b.0.total_cmp(&a.0));
    }
    let first = &mut near[..k];
    first.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    for &(_, j) in first.iter() {
        poly = cut(poly, planes, i, j);
        if poly.is_empty() {
            return poly;
        }
    }
    let mut sphere = bounding_sphere(&poly);
    for (j, q) in planes.iter().enumerate() {
        // Every vertex lies within `sphere.1` of `sphere.0`, so a plane that the whole sphere
        // is inside of cannot cut the outline.
        if j == i || q.normal.dot(sphere.0) + sphere.1 < q.d || near[..k].iter().any(|n| n.1 == j) {
            continue;
        }
        poly = cut(poly, planes, i, j);
        if poly.is_empty() {
            return poly;
        }
        sphere = bounding_sphere(&poly);
    }
    poly
}

/// Normals closer than this (1 − cos θ, θ ≈ 0.5 µrad) are one direction.
const SAME_DIRECTION: f64 = 1e-13;

/// Facet `i`'s outline `poly` cut by plane `j`. A plane parallel to facet `i` is decided
/// exactly, not by clipping: the outline lies in its own plane, so a coincident plane (a
/// facet listed twice) would cut each copy by rounding alone and could erase both; the first
/// listed keeps the facet. A parallel plane inside `i`'s removes it whole; one outside does
/// nothing.
fn cut(poly: Vec<DVec3>, planes: &[FacetPlane], i: usize, j: usize) -> Vec<DVec3> {
    let (p, q) = (&planes[i], &planes[j]);
    if p.normal.dot(q.normal) < 1.0 - SAME_DIRECTION {
        return clip(&poly, q);
    }
    let tol = 1e-12 * (p.d.abs() + q.d.abs());
    let outside = q.d < p.d - tol || (q.d <= p.d + tol && j < i);
    if outside { Vec::new() } else { poly }
}

/// A sphere about the vertices' mean that holds them all (padded for rounding).
fn bounding_sphere(poly: &[DVec3]) -> (DVec3, f64) {
    let c = poly.iter().copied().sum::<DVec3>() / poly.len().max(1) as f64;
    let r = poly.iter().map(|v| v.distance(c)).fold(0.0, f64::max);
    (c, r * (1.0 + 1e-9) + 1e-300)
}

pub(super) fn square_in_plane(p: &FacetPlane, half: f64) -> Vec<DVec3> {
    let (u, v) = p.normal.any_orthonormal_pair();
    // any_orthonormal_pair gives u × v = n, so this order is counter-clockwise about n.
    let c = p.normal * p.d;
    vec![
        c - u * half - v * half,
        c + u * half - v * half,
        c + u * half + v * half,
        c - u * half + v * half,
    ]
}

/// Sutherland–Hodgman: keep the part of `poly` inside `q` (n·x <= d).
pub(super) fn clip(poly: &[DVec3], q: &FacetPlane) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (k, &a) in poly.iter().enumerate() {
        let b = poly[(k + 1) % poly.len()];
        let da = q.normal.dot(a) - q.d;
        let db = q.normal.dot(b) - q.d;
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

pub(super) fn polygon_area(poly: &[DVec3]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut sum = DVec3::ZERO;
    for k in 1..poly.len() - 1 {
        sum += (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
    }
    0.5 * sum.length()
}
