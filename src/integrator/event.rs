//! What happens where a path meets a facet: absorption along the segment that ends there,
//! the stone's branch (or, at the camera's first facet, its reflection and a refraction both,
//! docs/physics.md §14; inside a stone, its way out and a reflection both, §15), the branch's
//! matrices per channel, and the parting of a spectral path's wavelengths where the branch
//! disperses them (§13).

use glam::DVec3;

use super::forks::{Forks, Walk};
use super::{CHANNELS, Channels, PathSamples, PathState, Transport, event_sample};
use crate::geometry::{Ray, ShapeHit};
use crate::materials::{ChannelMatrices, Coherence, Inside, SpectralMaterial};
use crate::sampling::Rng;
use crate::scene::Scene;

/// How an event from outside takes its branches (`render.split_reflection`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum FirstFacet {
    /// One branch, chosen by its probability.
    Choose,
    /// The reflection and a refracted branch, both followed (a camera path's first facet).
    Split,
    /// The refracted branch of a split event alone: a wavelength sub-path re-taking the event
    /// where its path parted, whose reflection the path has followed already.
    Refract,
}

/// A facet of stone `g` at distance `t` along `ray`, outward normal `n`: absorption along the
/// segment (from inside), the stone's choice of branch (at a camera path's first facet, its
/// reflection too, as a sub-path waiting in `forks`) and its matrices, the spectral
/// channels' share of it (parting a camera path's wavelengths into `forks` at its first
/// dispersive refraction; without, the hero goes on alone). Given `exit`, an event from
/// inside a stone whose ways out are split ([`Scene::split_exits`]) puts its refraction into
/// air there, to be followed at once, and goes on by its reflection (docs/physics.md §15).
/// `stone` holds the last stone met at the path's wavelengths ([`StoneCache`]). Returns the
/// direction the path goes on in, or `None` where it ends.
#[allow(clippy::too_many_arguments)]
pub(super) fn stone_event<T: Transport>(
    scene: &Scene,
    channels: &Channels,
    stone: &mut StoneCache,
    path: &mut PathState,
    beta: &mut T,
    ray: &Ray,
    (g, hit): (usize, ShapeHit),
    samples: &PathSamples,
    rng: &mut Rng,
    forks: Option<&mut Forks<T>>,
    exit: Option<&mut Option<Walk<T>>>,
) -> Option<DVec3> {
    let spectral = stone_at_wavelengths(stone, channels, scene, g);
    let at = (g, hit);
    branch_at(
        scene, spectral, channels, path, beta, ray, at, samples, rng, forks, exit,
    )
}

/// The stone a path met last, at the path's wavelengths (spectral model only): a path meets a
/// stone many times and its wavelengths never change along it. It lives beside the path, not
/// in its [`PathState`], so that the sub-paths and states copied at every split stay small; a
/// walk at other wavelengths (a parted sub-path) starts its own.
pub(super) type StoneCache = Option<(usize, SpectralMaterial)>;

/// [`stone_event`] with the stone at the path's wavelengths at hand (`spectral`).
#[allow(clippy::too_many_arguments)]
fn branch_at<T: Transport>(
    scene: &Scene,
    spectral: Option<&SpectralMaterial>,
    channels: &Channels,
    path: &mut PathState,
    beta: &mut T,
    ray: &Ray,
    (g, hit): (usize, ShapeHit),
    samples: &PathSamples,
    rng: &mut Rng,
    mut forks: Option<&mut Forks<T>>,
    exit: Option<&mut Option<Walk<T>>>,
) -> Option<DVec3> {
    let ShapeHit { t, normal: n, .. } = hit;
    let models = &scene.models;
    let stone = spectral.map_or(&scene.gems[g].material, |s| &s.hero);
    if let Some((_, state)) = path.inside {
        let wavelengths = channels.wavelengths(scene);
        beta.absorb(
            &stone.absorb(models, state, ray.dir, t, n, &wavelengths),
            -ray.dir,
        );
    }
    let u = event_sample(samples, &mut path.events, rng);
    let facet = match std::mem::replace(&mut path.first_facet, FirstFacet::Choose) {
        f if path.inside.is_none() && forks.is_some() => f,
        _ => FirstFacet::Choose,
    };
    let it = match path.inside {
        Some((_, state)) if path.split_exits && scene.split_exits[g] && exit.is_some() => {
            let [reflected, refracted] = stone.from_inside_split(models, state, ray.dir, n, u);
            if let (Some(out), Some(exit)) = (refracted, exit) {
                let depth = forks.as_ref().map_or(0, |f| f.depth) + 1;
                let mut way_out = split_off(
                    scene,
                    spectral,
                    channels,
                    path,
                    beta,
                    &out,
                    ray,
                    (g, hit),
                    depth,
                );
                way_out.path.split_exits = false;
                *exit = Some(way_out);
            }
            reflected
        }
        Some((_, state)) => stone.from_inside(models, state, ray.dir, n, u),
        None => {
            let one_wave = enters_as_one_wave(scene, (g, hit), stone, ray.dir, ray.at(t));
            match forks {
                Some(ref mut f) if facet != FirstFacet::Choose => {
                    let importance = beta.importance();
                    let [reflected, refracted] = stone.from_outside_split(
                        models,
                        ray.dir,
                        n,
                        u,
                        importance.as_ref(),
                        one_wave,
                    );
                    if let Some(r) = reflected.filter(|_| facet == FirstFacet::Split) {
                        let depth = f.depth + 1;
                        f.push(split_off(
                            scene,
                            spectral,
                            channels,
                            path,
                            beta,
                            &r,
                            ray,
                            (g, hit),
                            depth,
                        ));
                    }
                    refracted
                }
                _ if one_wave => stone.from_outside_as_one_wave(models, ray.dir, n, u),
                _ => stone.from_outside(models, ray.dir, n, u, beta.importance().as_ref()),
            }
        }
    }?;
    let at = (g, hit);
    Some(take_branch(
        scene, spectral, channels, path, beta, &it, ray, at, facet, forks,
    ))
}

/// Branch `it` of the event at stone `g`'s facet `hit` along `ray`, split off a path of state
/// `path` and throughput `beta` as a walk of its own from segment `depth`: the camera's first
/// reflection (§14) or a way out of the stone (§15).
#[allow(clippy::too_many_arguments)]
fn split_off<T: Transport>(
    scene: &Scene,
    spectral: Option<&SpectralMaterial>,
    channels: &Channels,
    path: &PathState,
    beta: &T,
    it: &crate::materials::Interaction,
    ray: &Ray,
    (g, hit): (usize, ShapeHit),
    depth: u32,
) -> Walk<T> {
    let t = hit.t;
    let (mut beta, mut path) = (beta.clone(), path.clone());
    let dir = take_branch(
        scene,
        spectral,
        channels,
        &mut path,
        &mut beta,
        it,
        ray,
        (g, hit),
        FirstFacet::Choose,
        None,
    );
    Walk {
        depth,
        ray: Ray::new(ray.at(t), dir),
        hit: None,
        beta,
        path,
        channels: *channels,
    }
}

/// The path takes branch `it` of its event at stone `g` (`spectral`: the stone at its
/// wavelengths): the branch's matrices per channel, the parting of its wavelengths where the
/// branch disperses them (into `forks`, each sub-path to re-take the event as `facet` took
/// it; without, the hero goes on alone), and what the path
/// remembers of the stone and its facet `hit` along `ray`. Returns the
/// direction it goes on in.
#[allow(clippy::too_many_arguments)]
fn take_branch<T: Transport>(
    scene: &Scene,
    spectral: Option<&SpectralMaterial>,
    channels: &Channels,
    path: &mut PathState,
    beta: &mut T,
    it: &crate::materials::Interaction,
    ray: &Ray,
    (g, hit): (usize, ShapeHit),
    facet: FirstFacet,
    forks: Option<&mut Forks<T>>,
) -> DVec3 {
    let n = hit.normal;
    let models = &scene.models;
    // A mirror reflection has the same direction at every wavelength.
    let mirror = match path.inside {
        Some((_, state)) => matches!((state, it.inside), (Inside::Iso, Some(Inside::Iso))),
        None => it.inside.is_none(),
    };
    let matrices = match spectral {
        Some(s) if path.secondaries => {
            s.channel_matrices(models, it, mirror, path.inside.is_some(), ray.dir, n)
        }
        _ => ChannelMatrices::Shared,
    };
    match &matrices {
        ChannelMatrices::PerChannel(m) => beta.interact(it, m, -ray.dir),
        ChannelMatrices::Shared => beta.interact(it, std::slice::from_ref(&it.mueller), -ray.dir),
        ChannelMatrices::EndSecondaries => {
            path.secondaries = false;
            let weight = match forks {
                Some(f) => f.part(beta, &path.before_parting(facet), channels, ray, (g, hit)),
                None => CHANNELS as f64,
            };
            beta.keep_channel(0, weight);
            beta.interact(it, std::slice::from_ref(&it.mueller), -ray.dir);
        }
    }
    if it.inside.is_none() {
        // A convex stone cannot be met again; a concave mesh can (its own queries step past
        // the point just left).
        path.skip_stone = scene.gems[g].solid.is_convex().then_some(g);
    }
    path.inside = it.inside.map(|state| (g, state));
    path.facet = hit.facet;
    path.count_emission = true;
    it.dir
}

/// Whether a camera ray along `d` meeting stone `g` at `p` (on facet `hit`) stays one
/// coherent o+e wave on its first segment inside ([`Coherence::PerSegment`]): that segment,
/// found by following the o direction to the stone's exit, is short of both the coherence
/// retardation and the pixel footprint.
fn enters_as_one_wave(
    scene: &Scene,
    (g, hit): (usize, ShapeHit),
    stone: &crate::materials::Material,
    d: DVec3,
    p: DVec3,
) -> bool {
    let (n, facet) = (hit.normal, hit.facet);
    let Coherence::PerSegment {
        footprint_mm,
        min_cos_axis,
    } = stone.coherence
    else {
        return false;
    };
    if !stone.splits(&scene.models) {
        return false;
    }
    let Some(d_o) = crate::optics::fresnel::refract(-d, n, stone.n_o) else {
        return false;
    };
    if d_o.dot(stone.axis).abs() <= min_cos_axis {
        return false;
    }
    match scene.gems[g].solid.exit(&Ray::new(p, d_o), facet) {
        Some(h) => stone.segment_is_coherent(d, d_o, n, h.t, h.normal, footprint_mm),
        None => false,
    }
}

/// Stone `g` at the path's wavelengths (spectral model only), from `cache` when that holds it.
fn stone_at_wavelengths<'a>(
    cache: &'a mut StoneCache,
    channels: &Channels,
    scene: &Scene,
    g: usize,
) -> Option<&'a SpectralMaterial> {
    let w = channels.0.as_ref()?;
    if !matches!(cache, Some((i, _)) if *i == g) {
        *cache = Some((g, scene.gems[g].material.at_wavelengths(w)));
    }
    cache.as_ref().map(|(_, s)| s)
}
