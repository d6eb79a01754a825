//! The interface amplitude problem: the boundary system of one event built from its waves, and
//! the solved amplitudes turned into an [`InterfaceResult`]; the linear algebra is in `solve`.

use glam::DVec3;
use num_complex::Complex64;

use super::complex::{Amp, ccross, cdot_r, cre, cscale, cv, normal_flux};
use super::crystal::{CrystalMode, Medium, Uniaxial};
use super::solve::{back_substitute, solve_isotropic_block, solve2, solve4};
use super::waves::{IncidentWave, ModeKind, OutgoingMode, incident_frame};

/// Result of [`interface`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceResult {
    /// Unit normal oriented along the incident energy flow (into the `to` medium).
    pub normal: DVec3,
    /// The s vector of the plane of incidence (common to all waves of the event).
    pub s: DVec3,
    /// Real unit E vectors of the incident columns: `[s, p_in]` for isotropic incidence,
    /// `[E_mode, 0]` for crystal-side incidence.
    pub incident_fields: [DVec3; 2],
    /// Number of incident columns (2 for isotropic incidence, 1 for a crystal eigenwave).
    pub columns: usize,
    /// `[reflected S/O, reflected P/E, transmitted S/O, transmitted P/E]`.
    pub modes: [OutgoingMode; 4],
}

impl InterfaceResult {
    /// The two reflected modes.
    pub fn reflected(&self) -> &[OutgoingMode] {
        &self.modes[..2]
    }

    /// The two transmitted modes.
    pub fn transmitted(&self) -> &[OutgoingMode] {
        &self.modes[2..]
    }

    /// Mode of the given kind, if this event has it (a reflected S wave only when the light
    /// comes from an isotropic medium, an O wave only in a crystal, …).
    pub fn mode(&self, kind: ModeKind) -> Option<&OutgoingMode> {
        let m = &self.modes[kind.slot()];
        (m.kind == kind).then_some(m)
    }

    /// Flux fractions of the four modes for incident Jones vector `jones` (sums to 1).
    pub fn flux_fractions(&self, jones: [Complex64; 2]) -> [f64; 4] {
        self.modes.map(|m| m.flux_fraction(jones))
    }

    /// Flux fractions of the four modes for an incident Stokes vector (sums to 1).
    pub fn flux_fractions_stokes(&self, stokes: [f64; 4]) -> [f64; 4] {
        self.modes.map(|m| m.flux_fraction_stokes(stokes))
    }
}

/// Per-mode internal data: refractive vector, unit field, propagating flag.
#[derive(Clone, Copy)]
pub(super) struct ModeData<A> {
    pub(super) n_vec: [A; 3],
    pub(super) field: [A; 3],
    pub(super) propagating: bool,
}

/// The normal components of `medium`'s two eigenwaves (the same twice for an isotropic one)
/// with tangential vector `t` leaving the interface along `d`
/// ([`Medium::normal_component`]).
pub(super) fn roots(medium: &Medium, t: DVec3, d: DVec3) -> [(Complex64, bool); 2] {
    match medium {
        Medium::Isotropic(_) => [medium.normal_component(CrystalMode::O, t, d); 2],
        Medium::Uniaxial(_) => [
            medium.normal_component(CrystalMode::O, t, d),
            medium.normal_component(CrystalMode::E, t, d),
        ],
    }
}

/// The two eigenwaves of `medium` with tangential vector `t` leaving the interface along `d`,
/// given their normal components ([`roots`]; real ones only if `A` is `f64`).
pub(super) fn mode_pair<A: Amp>(
    medium: &Medium,
    [(qo, po), (qe, pe)]: [(Complex64, bool); 2],
    t: DVec3,
    d: DVec3,
    s: DVec3,
) -> [ModeData<A>; 2] {
    let nv = |q: Complex64| -> [A; 3] {
        let q = A::root(q);
        [
            q * d.x + t.x.into(),
            q * d.y + t.y.into(),
            q * d.z + t.z.into(),
        ]
    };
    match medium {
        Medium::Isotropic(n) => {
            let (q, propagating) = (qo, po);
            let n_vec = nv(q);
            let p = cscale(ccross(n_vec, cv(s)), A::from(1.0 / n));
            [
                ModeData {
                    n_vec,
                    field: cv(s),
                    propagating,
                },
                ModeData {
                    n_vec,
                    field: p,
                    propagating,
                },
            ]
        }
        Medium::Uniaxial(x) => {
            let (no, ne) = (nv(qo), nv(qe));
            // Decide the degenerate basis jointly so the two fields never become parallel.
            let fallback = x.near_axis(no) || x.near_axis(ne);
            [
                ModeData {
                    n_vec: no,
                    field: x.mode_field(CrystalMode::O, no, s, fallback),
                    propagating: po,
                },
                ModeData {
                    n_vec: ne,
                    field: x.mode_field(CrystalMode::E, ne, s, fallback),
                    propagating: pe,
                },
            ]
        }
    }
}

/// Total internal reflection inside a crystal at an isotropic medium of index `n`: the
/// transmitted s and p waves are evanescent (N = T + qν with complex q, q² = n² − |T|²),
/// while the two reflected eigenwaves, the incident wave and their boundary rows are real.
///
/// The s and p columns are known in closed form (module doc: E = s, H̃ = N × s gives rows
/// (1, 0, 0, q); E = N × s / n, H̃ = −n s gives (0, q/n, −n, 0), using T ∥ e₂ and N·N = n²), so
/// [`solve_isotropic_block`]'s eliminated rows need only real × complex products:
/// q·row 0 − row 3 and −n·row 1 − (q/n)·row 2, with the crystal's columns real. Same
/// elimination, same pivots, so the same answers to rounding (tested); a TIR event was the
/// dearest interface event of a full-model render, at about 3 700 instructions in complex
/// arithmetic throughout (docs/performance.md).
fn solve_tir(
    f: &Frame,
    x: &Uniaxial,
    mode_in: CrystalMode,
    n: f64,
    [refl, trans]: [[(Complex64, bool); 2]; 2],
) -> Option<InterfaceResult> {
    let Frame {
        k, n_in, t, nu, s, ..
    } = *f;
    let from = Medium::Uniaxial(*x);
    let to = Medium::Isotropic(n);
    let n_vec_in = cv::<f64>(k * n_in);
    let field_in = x.mode_field(mode_in, n_vec_in, s, x.near_axis(n_vec_in));
    let rhs = f.rows(n_vec_in, field_in);
    let flux_in = normal_flux(rhs);
    if flux_in.is_nan() || flux_in <= 0.0 {
        return None;
    }
    let waves = mode_pair::<f64>(&from, refl, t, -nu, s);
    // The reflected columns enter the system with a minus sign (module doc).
    let [a, b] = waves.map(|w| f.rows(w.n_vec, w.field));
    let q = trans[0].0;
    let g = q * (1.0 / n);
    let row_s = [q * -a[0] + a[3], q * -b[0] + b[3]];
    let row_p = [g * a[2] + n * a[1], g * b[2] + n * b[1]];
    let rhs_s = q * rhs[0] - rhs[3];
    let rhs_p = g * -rhs[2] - n * rhs[1];
    let zero = Complex64::ZERO;
    let [[x0, x1], _] = solve2([row_s, row_p], [[rhs_s, zero], [rhs_p, zero]], 1)?;
    let rest = |r: usize| x0 * a[r] + x1 * b[r] + rhs[r];
    let xs = back_substitute([Complex64::ONE, q], |i| rest([0, 3][i]));
    let xp = back_substitute([g, Complex64::from(-n)], |i| rest([1, 2][i]));

    let reflected = |j: usize, w: &ModeData<f64>, col: &[f64; 4], amp: Complex64| {
        let kind = ModeKind::new(true, false, j);
        let flux = (-normal_flux(*col)).max(0.0);
        outgoing_mode(
            kind,
            &from,
            -nu,
            w.propagating,
            cre(w.n_vec),
            cre(w.field),
            (flux / flux_in).sqrt(),
            [amp, zero],
        )
    };
    let re_n = t + q.re * nu;
    let evanescent = |kind: ModeKind, re_field: DVec3, amp: Complex64| {
        outgoing_mode(kind, &to, nu, false, re_n, re_field, 0.0, [amp, zero])
    };
    Some(InterfaceResult {
        normal: nu,
        s,
        incident_fields: [cre(field_in), DVec3::ZERO],
        columns: 1,
        modes: [
            reflected(0, &waves[0], &a, x0),
            reflected(1, &waves[1], &b, x1),
            evanescent(ModeKind::TransmittedS, s, xs),
            evanescent(ModeKind::TransmittedP, re_n.cross(s) * (1.0 / n), xp),
        ],
    })
}

/// One outgoing wave from its solved amplitudes; `w` = √(F_mode/F_in).
fn outgoing_mode(
    kind: ModeKind,
    medium: &Medium,
    d: DVec3,
    propagating: bool,
    re_n: DVec3,
    re_field: DVec3,
    w: f64,
    amplitude: [Complex64; 2],
) -> OutgoingMode {
    let k = re_n.try_normalize().unwrap_or(d);
    OutgoingMode {
        kind,
        propagating,
        k,
        re_n,
        ray: if propagating {
            medium.ray_direction_unit(kind.crystal_mode(), k)
        } else {
            k
        },
        re_field,
        amplitude,
        flux_row: [amplitude[0] * w, amplitude[1] * w],
    }
}

/// Solve the plane-interface problem for any combination of isotropic and uniaxial media
/// (isotropic → crystal, crystal → isotropic with internal reflection and TIR, crystal →
/// crystal, isotropic → isotropic).
///
/// * `k_in`: incident wave normal (any length). For crystal-side incidence this is the wave
///   normal, not the ray; use [`Uniaxial::e_wave_normal_from_ray`] if only the ray is known.
/// * `normal`: interface normal, either sign (it is oriented along the incident energy flow).
/// * `incident`: incident medium and wave; `to`: the medium on the other side.
///
/// Returns `None` when the incident ray is parallel to the interface, when inputs are not
/// finite, or when the 4×4 system is numerically singular (only at exactly grazing geometry).
/// Formulation, root choices and conventions: see the module documentation.
pub fn interface(
    k_in: DVec3,
    normal: DVec3,
    incident: IncidentWave,
    to: &Medium,
) -> Option<InterfaceResult> {
    interface_solved(k_in, normal, incident, to, Solver::Structured)
}

/// How [`interface_solved`] solves its 4×4 system.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Solver {
    /// [`solve_isotropic_block`] when one medium is isotropic, else [`solve4`]; in real
    /// arithmetic when every wave propagates.
    Structured,
    /// [`Self::Structured`] always in complex arithmetic (the reference of the real one).
    #[cfg_attr(not(test), allow(dead_code))]
    StructuredComplex,
    /// Always [`solve4`] in complex arithmetic (the reference the structured solve is tested
    /// against).
    #[cfg_attr(not(test), allow(dead_code))]
    General,
}

pub(super) fn interface_solved(
    k_in: DVec3,
    normal: DVec3,
    incident: IncidentWave,
    to: &Medium,
    solver: Solver,
) -> Option<InterfaceResult> {
    let from = incident.medium();
    let mode_in = match incident {
        IncidentWave::Isotropic(_) => CrystalMode::O,
        IncidentWave::Crystal(_, m) => m,
    };
    let (nu, t, n_in, k) = incident_frame(&from, mode_in, k_in, normal)?;
    let s = if t.length_squared() > 1e-24 * n_in * n_in {
        t.cross(nu).normalize()
    } else {
        nu.any_orthonormal_vector()
    };
    let frame = Frame {
        k,
        n_in,
        t,
        nu,
        s,
        e2: nu.cross(s),
    };
    let refl = roots(&from, t, -nu);
    let trans = roots(to, t, nu);
    let fast = solver == Solver::Structured;
    if let (true, IncidentWave::Crystal(x, mode), Medium::Isotropic(n)) = (fast, incident, to)
        && refl[0].1
        && refl[1].1
        && !trans[0].1
    {
        return solve_tir(&frame, &x, mode, *n, [refl, trans]);
    }
    let real = fast && refl.iter().chain(&trans).all(|r| r.1);
    if real {
        solve_event::<f64>(&frame, incident, &from, to, [refl, trans], solver)
    } else {
        solve_event::<Complex64>(&frame, incident, &from, to, [refl, trans], solver)
    }
}

/// The geometry of one event: unit incident wave normal, its index, the tangential refractive
/// vector, the oriented normal and the (s, e₂ = ν × s) basis of the interface plane.
struct Frame {
    k: DVec3,
    n_in: f64,
    t: DVec3,
    nu: DVec3,
    s: DVec3,
    e2: DVec3,
}

impl Frame {
    /// A wave's rows of the boundary system: the tangential components
    /// `[E·s, E·e₂, H̃·s, H̃·e₂]` with H̃ = N × E (module doc).
    fn rows<A: Amp>(&self, n_vec: [A; 3], field: [A; 3]) -> [A; 4] {
        let h = ccross(n_vec, field);
        [
            cdot_r(field, self.s),
            cdot_r(field, self.e2),
            cdot_r(h, self.s),
            cdot_r(h, self.e2),
        ]
    }
}

/// The boundary system of an event built and solved in arithmetic `A` (`f64` only when every
/// root in `roots` = [reflected, transmitted] propagates).
fn solve_event<A: Amp>(
    f: &Frame,
    incident: IncidentWave,
    from: &Medium,
    to: &Medium,
    [refl, trans]: [[(Complex64, bool); 2]; 2],
    solver: Solver,
) -> Option<InterfaceResult> {
    let Frame {
        k, n_in, t, nu, s, ..
    } = *f;
    // Incident columns.
    let n_vec_in = cv::<A>(k * n_in);
    let (in_fields, columns): ([[A; 3]; 2], usize) = match incident {
        IncidentWave::Isotropic(_) => ([cv(s), cv(k.cross(s))], 2),
        IncidentWave::Crystal(x, m) => {
            let fb = x.near_axis(n_vec_in);
            ([x.mode_field(m, n_vec_in, s, fb), [A::ZERO; 3]], 1)
        }
    };
    let mut rhs = [[A::ZERO; 4]; 2];
    for (c, fld) in in_fields.iter().enumerate().take(columns) {
        rhs[c] = f.rows(n_vec_in, *fld);
    }
    let flux_in = normal_flux(rhs[0]);
    if flux_in.is_nan() || flux_in <= 0.0 {
        return None;
    }

    let refl = mode_pair::<A>(from, refl, t, -nu, s);
    let trans = mode_pair::<A>(to, trans, t, nu, s);
    let all = [refl[0], refl[1], trans[0], trans[1]];

    let mut m = [[A::ZERO; 4]; 4];
    for (j, md) in all.iter().enumerate() {
        let sign = if j < 2 { -1.0 } else { 1.0 };
        for (row, v) in f.rows(md.n_vec, md.field).into_iter().enumerate() {
            m[row][j] = v * sign;
        }
    }
    let from_iso = matches!(from, Medium::Isotropic(_));
    let to_iso = matches!(to, Medium::Isotropic(_));
    let structured = solver != Solver::General;
    let x = match (structured, from_iso, to_iso) {
        (true, true, false) => solve_isotropic_block(&m, &rhs, columns, [0, 1])?,
        (true, false, true) => solve_isotropic_block(&m, &rhs, columns, [2, 3])?,
        _ => solve4(m, rhs)?,
    };

    // Written out rather than `std::array::from_fn`, whose guard-and-push construction
    // copied each 150-byte mode through memcpy (15 % of a full-model render's profile).
    let mode = |j: usize| -> OutgoingMode {
        let md = all[j];
        let reflected = j < 2;
        let (medium, iso, d) = if reflected {
            (from, from_iso, -nu)
        } else {
            (to, to_iso, nu)
        };
        let kind = ModeKind::new(reflected, iso, j % 2);
        let flux = if md.propagating {
            // Along d: −ν for the reflected waves.
            let along_nu = normal_flux([m[0][j], m[1][j], m[2][j], m[3][j]]);
            (if reflected { -along_nu } else { along_nu }).max(0.0)
        } else {
            0.0
        };
        let w = (flux / flux_in).sqrt();
        let amplitude = [
            x[0][j].complex(),
            if columns == 2 {
                x[1][j].complex()
            } else {
                Complex64::ZERO
            },
        ];
        outgoing_mode(
            kind,
            medium,
            d,
            md.propagating,
            cre(md.n_vec),
            cre(md.field),
            w,
            amplitude,
        )
    };
    let modes = [mode(0), mode(1), mode(2), mode(3)];
    Some(InterfaceResult {
        normal: nu,
        s,
        incident_fields: [cre(in_fields[0]), cre(in_fields[1])],
        columns,
        modes,
    })
}
