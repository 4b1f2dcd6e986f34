//! Checkpoints: the complete state of a run at a step boundary, versioned, checksummed and
//! written atomically (temporary file, then rename), so a long run can be resumed after an
//! interruption with a bitwise identical continuation.
//!
//! What is saved is what the next step reads: every particle's position, velocity, density,
//! pressure and phase (by particle id), the step and time, the output frame count and the
//! wall-contact count, and the neighbour grid's state: its skin, and each particle's
//! position when the grid was last rebuilt and at the start of the last step (the store's
//! `start_pos`, the reference of the grid's one-step move). From those, [`Checkpoint::restore`]
//! rebuilds the cell order, the ghost set and the neighbour lists exactly as the
//! uninterrupted run holds them (they are kept over several steps, and the order of every
//! pair sum follows them). The scene text
//! (after `--set`) is stored too: a checkpoint only resumes the scene it was written for.
//!
//! Layout, little-endian: `SLOSHCKP`, format version (u32), payload length (u64), CRC-32 of
//! the payload (u32), payload. Version 3 added the skin after the grid state; version 2 (no
//! skin) resumes with the starting skin, bit for bit unless the run had widened it.
//! Version 1 (no grid state) still resumes: the grid is then rebuilt at the first step, a
//! continuation equal to round-off, not bit for bit.

use crate::clock::SimClock;
use crate::diagnostics::RunStatus;
use crate::math::{Point, Real, Vec2, wide};
use crate::neighbours::NeighbourGrid;
use crate::output::OutputClock;
use crate::particles::{Density, ParticleId, ParticleStore, Phase, Position, Pressure, Velocity};
use crate::schedule::NeighbourSearch;
use crate::simulation::Simulation;
use crate::tank::WallContacts;
use std::io::Write;
use std::path::Path;

const MAGIC: &[u8; 8] = b"SLOSHCKP";
const VERSION: u32 = 3;

/// One particle's saved state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Saved {
    pos: Point,
    vel: Vec2,
    rho: Real,
    pressure: Real,
    phase: Phase,
}

/// A checkpoint in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The scene text the run was built from (after `--set`).
    pub scene_text: String,
    /// Steps completed.
    pub step: u64,
    /// Simulated time \[s\].
    pub time: f64,
    output_frames: u64,
    wall_reflections: u64,
    particles: Vec<Saved>,
    /// By particle id: position at the last grid rebuild and at the last step's start; empty
    /// before the first step (or from a version 1 file).
    grid: Vec<(Point, Point)>,
    /// The neighbour grid's skin \[m\]; 0 from a version 1 or 2 file (the starting skin).
    skin: Real,
}

impl Checkpoint {
    /// Captures the state of `sim` (between steps).
    pub fn capture(sim: &mut Simulation, scene_text: &str) -> Self {
        let clock = sim.clock().clone();
        let n = sim.particle_count();
        let mut particles = vec![
            Saved {
                pos: Point::ZERO,
                vel: Vec2::ZERO,
                rho: 0.0,
                pressure: 0.0,
                phase: Phase::Interior,
            };
            n
        ];
        let mut query = sim.world.query::<(
            &ParticleId,
            &Position,
            &Velocity,
            &Density,
            &Pressure,
            &Phase,
        )>();
        for (id, pos, vel, rho, p, phase) in query.iter(&sim.world) {
            particles[id.0 as usize] = Saved {
                pos: pos.0,
                vel: vel.0,
                rho: rho.0,
                pressure: p.0,
                phase: *phase,
            };
        }
        let store = sim.world.resource::<ParticleStore>();
        let nb = sim.world.resource::<NeighbourGrid>();
        let mut grid = Vec::new();
        if nb.binned_pos.len() == n {
            grid.resize(n, (Point::ZERO, Point::ZERO));
            for (k, &id) in store.id.iter().enumerate() {
                grid[id as usize] = (nb.binned_pos[k], store.start_pos[k]);
            }
        }
        Self {
            scene_text: scene_text.to_string(),
            step: clock.step,
            time: clock.time,
            output_frames: sim
                .world
                .get_resource::<OutputClock>()
                .map_or(0, |o| o.frames),
            wall_reflections: sim.world.resource::<WallContacts>().total,
            particles,
            grid,
            skin: nb.skin,
        }
    }

    /// Puts the saved state into `sim`, built from the same scene. The initialisation pass
    /// is skipped: the state is already that of the end of a step.
    pub fn restore(&self, sim: &mut Simulation) -> Result<(), String> {
        if sim.particle_count() != self.particles.len() {
            return Err(format!(
                "the checkpoint holds {} particles, the scene makes {}",
                self.particles.len(),
                sim.particle_count()
            ));
        }
        let mut query = sim.world.query::<(
            &ParticleId,
            &mut Position,
            &mut Velocity,
            &mut Density,
            &mut Pressure,
            &mut Phase,
        )>();
        for (id, mut pos, mut vel, mut rho, mut p, mut phase) in query.iter_mut(&mut sim.world) {
            let s = self.particles[id.0 as usize];
            pos.0 = s.pos;
            vel.0 = s.vel;
            rho.0 = s.rho;
            p.0 = s.pressure;
            *phase = s.phase;
        }
        {
            let mut clock = sim.world.resource_mut::<SimClock>();
            clock.step = self.step;
            clock.time = self.time;
        }
        if let Some(mut out) = sim.world.get_resource_mut::<OutputClock>() {
            out.frames = self.output_frames;
        }
        sim.world.resource_mut::<WallContacts>().total = self.wall_reflections;
        if !self.grid.is_empty() {
            self.restore_grid(sim);
        }
        sim.world.resource_mut::<RunStatus>().initialised = true;
        Ok(())
    }

    /// Rebuilds the grid, ghosts and lists from the positions of the last rebuild, as the
    /// uninterrupted run built them (the [`NeighbourSearch`] schedule the steps run, so
    /// whatever wall treatment the simulation has), then puts the current positions back.
    fn restore_grid(&self, sim: &mut Simulation) {
        let set_positions = |sim: &mut Simulation, at: &dyn Fn(usize) -> Point| {
            let mut query = sim.world.query::<(&ParticleId, &mut Position)>();
            for (id, mut pos) in query.iter_mut(&mut sim.world) {
                pos.0 = at(id.0 as usize);
            }
        };
        set_positions(sim, &|id| self.grid[id].0);
        let mut nb = sim.world.resource_mut::<NeighbourGrid>();
        nb.set_skin(self.skin);
        nb.request_rebuild();
        sim.world.run_schedule(NeighbourSearch);
        set_positions(sim, &|id| self.particles[id].pos);
        let mut store = sim.world.resource_mut::<ParticleStore>();
        let store = &mut *store;
        for (id, &(_, start)) in self.grid.iter().enumerate() {
            store.start_pos[store.slot_of_id[id] as usize] = start;
        }
    }

    fn payload(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + self.scene_text.len() + self.particles.len() * 49);
        b.extend_from_slice(&(self.scene_text.len() as u64).to_le_bytes());
        b.extend_from_slice(self.scene_text.as_bytes());
        b.extend_from_slice(&self.step.to_le_bytes());
        b.extend_from_slice(&self.time.to_le_bytes());
        b.extend_from_slice(&self.output_frames.to_le_bytes());
        b.extend_from_slice(&self.wall_reflections.to_le_bytes());
        b.extend_from_slice(&(self.particles.len() as u64).to_le_bytes());
        for s in &self.particles {
            let (v, p) = (s.vel, s.pos);
            for x in [
                p.x,
                p.y,
                wide(v.x),
                wide(v.y),
                wide(s.rho),
                wide(s.pressure),
            ] {
                b.extend_from_slice(&x.to_le_bytes());
            }
            b.push(s.phase as u8);
        }
        b.extend_from_slice(&(self.grid.len() as u64).to_le_bytes());
        for (binned, gathered) in &self.grid {
            for x in [binned.x, binned.y, gathered.x, gathered.y] {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&wide(self.skin).to_le_bytes());
        b
    }

    /// Writes the checkpoint atomically: `path` is either the old file or the complete new one.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        let payload = self.payload();
        let tmp = path.with_extension("ckpt.tmp");
        {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(MAGIC)?;
            f.write_all(&VERSION.to_le_bytes())?;
            f.write_all(&(payload.len() as u64).to_le_bytes())?;
            f.write_all(&crc32fast::hash(&payload).to_le_bytes())?;
            f.write_all(&payload)?;
            f.sync_all()?;
        }
        std::fs::rename(&tmp, path)
    }

    /// Reads a checkpoint written by a run of `scene_text` (the scene after its `--set`
    /// overrides); one of another scene is an error saying so, as are those of [`Self::read`].
    pub fn read_for(path: &Path, scene_text: &str) -> Result<Self, String> {
        let checkpoint = Self::read(path)?;
        if checkpoint.scene_text == scene_text {
            Ok(checkpoint)
        } else {
            Err("written for a different scene or different --set overrides".into())
        }
    }

    /// Reads a checkpoint; a wrong magic, version, length or checksum is an error saying so.
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
        if bytes.len() < 24 || &bytes[..8] != MAGIC {
            return Err("not a slosh-ecs checkpoint".into());
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if !(1..=VERSION).contains(&version) {
            return Err(format!(
                "checkpoint format version {version}, this build reads {VERSION}"
            ));
        }
        let len = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        let crc = u32::from_le_bytes(bytes[20..24].try_into().unwrap());
        let payload = &bytes[24..];
        if payload.len() != len {
            return Err(format!(
                "truncated or padded: {} payload bytes, the header says {len}",
                payload.len()
            ));
        }
        if crc32fast::hash(payload) != crc {
            return Err("corrupt: the checksum does not match".into());
        }
        let mut r = Reader { b: payload, at: 0 };
        let text_len = r.u64()? as usize;
        let scene_text = String::from_utf8(r.take(text_len)?.to_vec())
            .map_err(|_| "corrupt: the scene text is not UTF-8".to_string())?;
        let step = r.u64()?;
        let time = r.f64()?;
        let output_frames = r.u64()?;
        let wall_reflections = r.u64()?;
        let n = r.u64()? as usize;
        let mut particles = Vec::with_capacity(n.min(payload.len() / 49));
        for _ in 0..n {
            let v: Vec<f64> = (0..6).map(|_| r.f64()).collect::<Result<_, _>>()?;
            let phase = match r.take(1)?[0] {
                0 => Phase::Interior,
                1 => Phase::FreeSurface,
                p => return Err(format!("corrupt: unknown phase {p}")),
            };
            particles.push(Saved {
                pos: Point::new(v[0], v[1]),
                vel: Vec2::new(v[2] as Real, v[3] as Real),
                rho: v[4] as Real,
                pressure: v[5] as Real,
                phase,
            });
        }
        let mut grid = Vec::new();
        if version >= 2 {
            let m = r.u64()? as usize;
            if m != 0 && m != n {
                return Err(format!("corrupt: grid state for {m} of {n} particles"));
            }
            for _ in 0..m {
                let v: Vec<f64> = (0..4).map(|_| r.f64()).collect::<Result<_, _>>()?;
                grid.push((Point::new(v[0], v[1]), Point::new(v[2], v[3])));
            }
        }
        let skin = if version >= 3 { r.real()? } else { 0.0 };
        Ok(Self {
            scene_text,
            step,
            time,
            output_frames,
            wall_reflections,
            particles,
            grid,
            skin,
        })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| "corrupt: the payload ends early".to_string())?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }

    /// A particle quantity: stored as `f64` whatever [`Real`] is, so checkpoints are
    /// readable across precisions.
    fn real(&mut self) -> Result<Real, String> {
        Ok(self.f64()? as Real)
    }
}
