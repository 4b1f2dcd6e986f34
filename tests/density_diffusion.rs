//! δ-SPH density diffusion against its formula summed over every pair by brute force, and
//! its properties: it smooths a density bump; Fourtakas et al. 2019's form leaves a fluid at
//! rest in hydrostatic balance alone; Antuono et al. 2010's renormalised form leaves any
//! linear density field alone, next to the free surface too; tapered off near the free surface
//! it leaves the surface layer alone and the interior as it was.

use slosh_ecs::particles::ParticleStore;
use slosh_ecs::prelude::*;
use slosh_ecs::systems::continuity_momentum::continuity_momentum;
use slosh_ecs::systems::density_diffusion::{diffuse_density, diffuse_density_renormalised};

mod common;

/// Dρ/Dt just before and just after the diffusion, and the state it saw, in the first
/// predictor evaluation.
#[derive(Resource, Default)]
struct Seen {
    before: Vec<Real>,
    after: Vec<Real>,
    pos: Vec<Point>,
    rho: Vec<Real>,
    mass: Vec<Real>,
    sound_speed: Vec<Real>,
}

fn before(store: Res<ParticleStore>, clock: Res<SimClock>, mut seen: ResMut<Seen>) {
    if clock.step == 0 && clock.stage == Stage::Predictor {
        seen.before = store.rates.iter().map(|r| r.drho).collect();
        seen.pos.clone_from(&store.pos);
        seen.rho.clone_from(&store.rho);
        seen.mass.clone_from(&store.mass);
        seen.sound_speed.clone_from(&store.sound_speed);
    }
}

fn after(store: Res<ParticleStore>, clock: Res<SimClock>, mut seen: ResMut<Seen>) {
    if clock.step == 0 && clock.stage == Stage::Predictor {
        seen.after = store.rates.iter().map(|r| r.drho).collect();
    }
}

/// The diffusion's two forms, and Antuono's tapered off near the free surface.
#[derive(Clone, Copy, PartialEq)]
enum Form {
    Fourtakas,
    Antuono,
    AntuonoTapered,
}

/// A tank at rest with δ-SPH of `form`, its densities perturbed by `bump`; what the first
/// predictor evaluation saw.
fn first_evaluation(form: Form, bump: impl Fn(Point) -> Real) -> (Seen, f64, f64) {
    let name = match form {
        Form::Fourtakas => "form: Fourtakas",
        Form::Antuono => "form: Antuono",
        Form::AntuonoTapered => "form: Antuono, near_surface: Taper",
    };
    let diffusion = format!("scheme.density_diffusion=Some((delta: 0.1, {name}))");
    let scene = common::scene(
        "hydrostatic.ron",
        &[
            "fluid.spacing=0.03",
            "scheme.time_step=4.5e-4",
            diffusion.as_str(),
        ],
    );
    let mut sim = Simulation::from_scene(&scene);
    sim.insert_resource(Seen::default());
    let before = before.after(continuity_momentum).in_set(EvalSet::Rates);
    match form {
        Form::Fourtakas => sim.add_systems(Evaluation, before.before(diffuse_density)),
        Form::Antuono | Form::AntuonoTapered => {
            sim.add_systems(Evaluation, before.before(diffuse_density_renormalised))
        }
    };
    sim.add_systems(Evaluation, after.in_set(EvalSet::Last));
    sim.initialise().unwrap();
    {
        let mut q = sim.world.query::<(&Position, &mut Density)>();
        for (p, mut rho) in q.iter_mut(&mut sim.world) {
            rho.0 += bump(p.0);
        }
    }
    sim.step().unwrap();
    let fluid = *sim.world.resource::<slosh_ecs::fluid::Fluid>();
    let seen = sim.world.remove_resource::<Seen>().unwrap();
    (seen, wide(fluid.kernel.h()), wide(fluid.sound_speed))
}

#[test]
fn the_diffusion_equals_its_formula_summed_over_every_pair() {
    let (seen, h, c0) = first_evaluation(Form::Fourtakas, |p| {
        (3.0 * (7.0 * p.x).sin() * (5.0 * p.y).cos()) as Real
    });
    let kernel = QuinticKernel::new(h as Real);
    let n = seen.pos.len();
    let exact: Vec<f64> = (0..n)
        .map(|i| {
            let c_i = wide(seen.sound_speed[i]);
            (0..n)
                .filter_map(|j| {
                    let r_ij = seen.pos[i] - seen.pos[j];
                    let r = r_ij.length();
                    if i == j || r >= wide(kernel.support()) {
                        return None;
                    }
                    let grad = wide2(kernel.gradient(narrow2(r_ij), r as Real));
                    // ρⱼᵢᴴ = (ρᵢ/cᵢ²) f·(rⱼ − rᵢ), f = (0, −g).
                    let hydrostatic = wide(seen.rho[i]) / (c_i * c_i) * (-9.81 * -r_ij.y);
                    let rho_ji = wide(seen.rho[j] - seen.rho[i]);
                    let v_j = wide(seen.mass[j] / seen.rho[j]);
                    Some(
                        0.1 * h * c0 * 2.0 * (rho_ji - hydrostatic) * (-r_ij.dot(grad))
                            / (r * r + 0.01 * h * h)
                            * v_j,
                    )
                })
                .sum()
        })
        .collect();
    let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    for (i, exact) in exact.iter().enumerate() {
        let got = wide(seen.after[i] - seen.before[i]);
        assert!(
            (got - exact).abs() < 1e-9 * scale,
            "particle {i}: {got} against {exact}"
        );
    }
}

#[test]
fn it_smooths_a_bump_and_leaves_hydrostatic_balance_alone() {
    let centre = Point::new(0.0, 0.15);
    let (bumped, ..) = first_evaluation(Form::Fourtakas, |p| {
        if (p - centre).length() < 0.035 {
            1.0
        } else {
            0.0
        }
    });
    let (still, ..) = first_evaluation(Form::Fourtakas, |_| 0.0);
    let change = |s: &Seen, k: usize| wide(s.after[k] - s.before[k]);
    // The bumped particles lose density, their neighbours gain it.
    let mut at_bump = 0;
    for k in 0..bumped.pos.len() {
        if (bumped.pos[k] - centre).length() < 0.035 {
            assert!(
                change(&bumped, k) < 0.0,
                "particle {k} at {}",
                bumped.pos[k]
            );
            at_bump += 1;
        }
    }
    assert!(at_bump > 0);
    // At rest, away from the free surface (where the kernel is cut), next to nothing.
    let bump_rate = (0..bumped.pos.len())
        .map(|k| change(&bumped, k).abs())
        .fold(0.0, f64::max);
    let still_rate = (0..still.pos.len())
        .filter(|&k| still.pos[k].y < 0.15)
        .map(|k| change(&still, k).abs())
        .fold(0.0, f64::max);
    // 1.6·10⁻⁴ measured; ρ₀/c₀² in place of ρᵢ/cᵢ² gives 1.1·10⁻³.
    assert!(
        still_rate < 5e-4 * bump_rate,
        "at rest {still_rate} against a 1 kg/m³ bump's {bump_rate}"
    );
}

/// A density field linear in x and z on top of the hydrostatic one: Antuono's form feels
/// none of it wherever the particle's neighbours have whole neighbourhoods of fluid (the
/// renormalised gradients are exact for a linear field, the free surface's cut kernel
/// included; the ghosts continue only the hydrostatic part, so the walls' reach is left
/// out), while Fourtakas's diffuses it at the free surface.
#[test]
fn the_renormalised_form_leaves_a_linear_field_alone_at_the_free_surface() {
    let linear = |p: Point| (4.0 * p.x - 6.0 * p.y) as Real;
    let (antuono, h, _) = first_evaluation(Form::Antuono, linear);
    let (fourtakas, ..) = first_evaluation(Form::Fourtakas, linear);
    let support = 3.0 * h;
    let (half_length, depth) = (0.865, 0.3);
    let far_from_walls = |p: Point| p.x.abs() < half_length - 2.0 * support && p.y > 2.0 * support;
    let change = |s: &Seen, k: usize| wide(s.after[k] - s.before[k]).abs();
    let near_surface: Vec<usize> = (0..antuono.pos.len())
        .filter(|&k| far_from_walls(antuono.pos[k]) && antuono.pos[k].y > depth - support)
        .collect();
    assert!(near_surface.len() > 20, "{} particles", near_surface.len());
    let fourtakas_rate = near_surface
        .iter()
        .map(|&k| change(&fourtakas, k))
        .fold(0.0, f64::max);
    let antuono_rate = near_surface
        .iter()
        .map(|&k| change(&antuono, k))
        .fold(0.0, f64::max);
    assert!(fourtakas_rate > 0.0);
    // What is left is the Tait hydrostatic profile's curvature, which no linear correction
    // removes: 5.5·10⁻⁴ measured.
    assert!(
        antuono_rate < 2e-3 * fourtakas_rate,
        "renormalised {antuono_rate} against {fourtakas_rate}"
    );
}

/// Tapered off where the free surface cuts the kernel: a density bump in the top row changes
/// no rate of the top row (each of its pairs has a particle whose support is cut: weight
/// 0), where the plain form diffuses it; a bump deep inside changes the same rates as the
/// plain form's, to round-off (every pair it reaches has full supports: weight 1).
#[test]
fn the_taper_leaves_the_surface_layer_alone_and_the_interior_as_it_was() {
    let (spacing, depth) = (0.03, 0.3);
    let top_row = |p: Point| p.y > depth - spacing;
    let top_bump = |p: Point| if top_row(p) { 1.0 } else { 0.0 };
    let (plain, ..) = first_evaluation(Form::Antuono, top_bump);
    let (tapered, ..) = first_evaluation(Form::AntuonoTapered, top_bump);
    let change = |s: &Seen, k: usize| wide(s.after[k] - s.before[k]);
    let top: Vec<usize> = (0..plain.pos.len())
        .filter(|&k| top_row(plain.pos[k]))
        .collect();
    assert!(top.len() > 20, "{} particles in the top row", top.len());
    let plain_top = top
        .iter()
        .map(|&k| change(&plain, k).abs())
        .fold(0.0, f64::max);
    let tapered_top = top
        .iter()
        .map(|&k| change(&tapered, k).abs())
        .fold(0.0, f64::max);
    assert!(plain_top > 0.0);
    assert!(
        tapered_top < 1e-12 * plain_top,
        "tapered {tapered_top} against plain {plain_top}"
    );

    // Deep enough that no bumped particle's support reaches the two top rows, the only ones
    // whose support the surface cuts at this spacing.
    let centre = Point::new(0.0, 0.08);
    let deep_bump = |p: Point| {
        if (p - centre).length() < 0.035 {
            1.0
        } else {
            0.0
        }
    };
    let (plain, ..) = first_evaluation(Form::Antuono, deep_bump);
    let (tapered, ..) = first_evaluation(Form::AntuonoTapered, deep_bump);
    let scale = (0..plain.pos.len())
        .map(|k| change(&plain, k).abs())
        .fold(0.0, f64::max);
    for k in (0..plain.pos.len()).filter(|&k| (plain.pos[k] - centre).length() < 0.035) {
        let (a, b) = (change(&plain, k), change(&tapered, k));
        assert!(
            (a - b).abs() < 1e-9 * scale,
            "particle {k}: {b} against {a}"
        );
    }
}
