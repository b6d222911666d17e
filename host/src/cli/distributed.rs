//! `hisplat render --distributed`: brick-parallel (sort-last) rendering over
//! MPI. Each rank loads the same input (a mapped file is read only where
//! its slab's samples reach), renders its slab across z ([`slabs::split`],
//! the core's clip) into a partial image, and the partial images are
//! composited by direct send: rank `k` owns a band of image rows, receives
//! that band of every rank's partial image, composites them in the slabs'
//! visibility order, and rank 0 gathers the bands and writes the outputs.
//! A failure on any rank (a bad file, a refused scene) is gathered to rank
//! 0, which says which rank failed and why; every rank then stops.

use mpi::datatype::{Partition, PartitionMut};
use mpi::traits::*;
use mpi::Count;

use super::args::RenderArgs;
use super::job::Job;
use super::render::Prepared;
use crate::error::{Error, Result};
use crate::slabs::{balanced, finish, order, over, partial, split, work, Partial, Slab};
use crate::Rendered;
use hisplat_core::{Bricks, Mode, Stats, Warp};
use mpi::collective::SystemOperation;

/// Runs the render on every rank of the job (one rank without `mpirun`).
pub(crate) fn run(a: &RenderArgs, scene_file: Option<String>) -> Result<()> {
    let universe =
        mpi::initialize().ok_or_else(|| Error::System("MPI was initialised already".into()))?;
    let world = universe.world();
    let (rank, ranks) = (world.rank() as usize, world.size() as usize);
    let prepared = agree(&world, Prepared::new(a).and_then(|p| refusals(a, p)))?;
    if ranks == 1 {
        // One rank is the ordinary render: the same bytes.
        let job = &prepared.job;
        let (r, times, plan) = job.render(&job.scene, a.numeric, a.repeat, Some("render"))?;
        let extra = [("ranks".to_string(), 1.into())].into_iter().collect();
        return prepared.deliver(a, (&r, &times, &plan), scene_file, extra);
    }
    let job = &prepared.job;
    let scene = &job.scene;
    let slabs = cut(&world, job)?;
    let slab = &slabs[rank];
    let mut mine = scene.clone();
    mine.clip = Some(slab.clip);
    mine.background = [0.0; 3];
    let eye = scene.camera.basis().map_err(Error::Core)?.eye;
    let front_to_back = order(ranks, eye);
    let colour = !scene.absorption_only;
    let (w, h) = (scene.width as usize, scene.height as usize);
    let bands: Vec<(usize, usize)> = (0..ranks)
        .map(|k| (k * h / ranks * w, (k + 1) * h / ranks * w))
        .collect();
    let (mut times, mut beyond) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..a.repeat.max(1) {
        world.barrier();
        let start = std::time::Instant::now();
        let rendered = job.render(&mine, a.numeric, 1, (rank == 0).then_some("render"));
        let own_ms = start.elapsed().as_secs_f64() * 1e3;
        let (part, stats, plan) = agree(&world, rendered).map(|(r, _, plan)| {
            let stats = r.stats;
            (partial(&r, colour), stats, plan)
        })?;
        let band = exchange(&world, &part, &bands, &front_to_back);
        let image = gather(&world, &band, &bands);
        let stats = total(&world, stats);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        times.push(ms);
        let spent = render_times(&world, own_ms);
        // What the frame cost beyond its slowest rank's render: the
        // exchange, the compositing and the waits (rank 0 knows).
        beyond.push(ms - spent.iter().copied().fold(0.0, f64::max));
        last = image.map(|img| (img, stats, plan, spent));
    }
    let Some((image, stats, plan, spent)) = last else {
        return Ok(()); // the other ranks: rank 0 writes
    };
    times.sort_by(f64::total_cmp);
    beyond.sort_by(f64::total_cmp);
    let (linear, alpha) = finish(&image, colour, scene.background);
    let r = Rendered::new(
        (w as u32, h as u32),
        linear,
        alpha,
        stats,
        times[times.len() / 2],
    );
    let image_bytes = (w * h * std::mem::size_of::<[f32; 4]>()) as u64;
    // Each rank sends every band but its own, then every band but rank
    // 0's travels once more, to rank 0.
    let first = image_bytes * bands[0].1 as u64 / (w * h) as u64;
    let exchanged = (ranks as u64 - 1) * image_bytes + (image_bytes - first);
    let cuts: Vec<String> = slabs[1..]
        .iter()
        .map(|s| format!("{}", s.clip.lo))
        .collect();
    eprintln!(
        "distributed: {ranks} ranks, slabs across z cut at {}; {} bytes exchanged per frame ({:.2} images); ranks rendered in {} ms",
        cuts.join(", "),
        exchanged,
        exchanged as f64 / image_bytes as f64,
        spent.iter().map(|t| format!("{t:.1}")).collect::<Vec<_>>().join(", ")
    );
    let extra = [
        ("ranks".to_string(), ranks.into()),
        ("bytes_exchanged".to_string(), exchanged.into()),
        ("image_bytes".to_string(), image_bytes.into()),
        ("rank_render_ms".to_string(), spent.into()),
        ("composite_ms".to_string(), beyond[beyond.len() / 2].into()),
    ]
    .into_iter()
    .collect();
    prepared.deliver(a, (&r, &times, &plan), scene_file, extra)
}

/// The slabs across z, one per rank: sharing the estimated work (the
/// bricks that may show, from a summary the ranks build a share each of;
/// it becomes the job's summary), or equal in slices without a summary.
/// Every step that can fail on one rank is agreed before the next
/// collective, so no rank waits for one that left.
fn cut(world: &impl Communicator, job: &Job) -> Result<Vec<Slab>> {
    let ranks = world.size() as usize;
    let geometry = job
        .geometry()
        .and_then(|(dims, _)| Ok((dims, job.plan(&job.scene)?.reach(2))));
    let (dims, reach) = agree(world, geometry)?;
    let Some(part) = agree(world, share(world, job, dims))? else {
        return Ok(split(dims[2], ranks, reach));
    };
    let whole = reduce(world, &part);
    let slabs = agree(
        world,
        Bricks::view(&whole, dims)
            .map(|b| balanced(&work(&b, &job.scene.transfer), ranks, reach))
            .map_err(Error::Core),
    )?;
    if let Some(cache) = &job.bricks {
        let _ = cache.set(Some(whole));
    }
    Ok(slabs)
}

/// This rank's share of the volume's brick summary (`--skip-empty`;
/// `None` without it, or for coefficients): the bricks over its share of
/// the slices, the others empty (`[∞, −∞]`).
fn share(world: &impl Communicator, job: &Job, dims: [usize; 3]) -> Result<Option<Vec<[f32; 2]>>> {
    if job.bricks.is_none() || job.coded.is_some() {
        return Ok(None);
    }
    let vol = job.samples()?;
    let (rank, ranks) = (world.rank() as usize, world.size() as usize);
    let rows = rank * dims[2] / ranks..(rank + 1) * dims[2] / ranks;
    let mut part = vec![[0f32; 2]; Bricks::len(dims)];
    Bricks::build_rows(&vol, rows, &mut part)?;
    Ok(Some(part))
}

/// The ranks' shares reduced to the whole summary: every slice is some
/// rank's, and a range is the extremes of its voxels, so the minimum of
/// the minima and the maximum of the maxima are exactly the whole
/// volume's ranges.
fn reduce(world: &impl Communicator, part: &[[f32; 2]]) -> Vec<[f32; 2]> {
    let lows: Vec<f32> = part.iter().map(|r| r[0]).collect();
    let highs: Vec<f32> = part.iter().map(|r| r[1]).collect();
    let (mut lo, mut hi) = (vec![0f32; lows.len()], vec![0f32; highs.len()]);
    world.all_reduce_into(&lows[..], &mut lo[..], SystemOperation::min());
    world.all_reduce_into(&highs[..], &mut hi[..], SystemOperation::max());
    lo.into_iter().zip(hi).map(|(a, b)| [a, b]).collect()
}

/// What a distributed render cannot do, said before any work.
fn refusals(a: &RenderArgs, p: Prepared) -> Result<Prepared> {
    let s = &p.job.scene;
    if s.mode != Mode::Emission {
        return Err(Error::usage(
            "--distributed composites colour and transmittance: an intensity projection (--mode) is not distributed",
        ));
    }
    if s.warp == Warp::Once {
        return Err(Error::usage(
            "--distributed with --warp once: each slab's image would have to composite before the warp; use --warp per-plane",
        ));
    }
    if s.preintegration.is_some() {
        return Err(Error::usage(
            "--distributed with pre-integration: a segment starts at the previous plane's sample, which may lie in another slab",
        ));
    }
    if a.orbit > 0 {
        return Err(Error::usage("--distributed renders one frame: no --orbit"));
    }
    if a.render_size.is_some() {
        return Err(Error::usage(
            "--distributed writes the composited image as rendered: no --render-size",
        ));
    }
    Ok(p)
}

/// Every rank's `r`, agreed: when any rank failed, rank 0 returns an error
/// naming each failed rank and its reason, the others a short one (the
/// message is rank 0's to print) — and no rank goes on to wait for a
/// collective the failed ones will never join.
fn agree<T>(world: &impl Communicator, r: Result<T>) -> Result<T> {
    let ok = Count::from(r.is_ok());
    let mut all = vec![0 as Count; world.size() as usize];
    world.all_gather_into(&ok, &mut all[..]);
    if all.iter().all(|&v| v == 1) {
        return r;
    }
    let mine = r.as_ref().err().map(|e| e.to_string()).unwrap_or_default();
    let root = world.process_at_rank(0);
    if world.rank() != 0 {
        if r.is_err() {
            root.send(mine.as_bytes());
        }
        return Err(Error::Quiet);
    }
    let mut said = Vec::new();
    for (k, &v) in all.iter().enumerate() {
        if v == 1 {
            continue;
        }
        let text = if k == 0 {
            mine.clone()
        } else {
            let (bytes, _) = world.process_at_rank(k as i32).receive_vec::<u8>();
            String::from_utf8_lossy(&bytes).into_owned()
        };
        said.push(format!("rank {k}: {text}"));
    }
    Err(Error::System(said.join("; ")))
}

/// Direct send: every rank sends band `k` of its partial image to rank
/// `k` and composites the bands it receives in visibility order.
fn exchange(
    world: &impl Communicator,
    part: &Partial,
    bands: &[(usize, usize)],
    front_to_back: &[usize],
) -> Partial {
    let rank = world.rank() as usize;
    let floats = |n: usize| (n * 4) as Count;
    let counts: Vec<Count> = bands.iter().map(|b| floats(b.1 - b.0)).collect();
    let displs: Vec<Count> = bands.iter().map(|b| floats(b.0)).collect();
    let (lo, hi) = bands[rank];
    let n = hi - lo;
    let recv_counts = vec![floats(n); bands.len()];
    let recv_displs: Vec<Count> = (0..bands.len()).map(|j| floats(j * n)).collect();
    let send: &[f32] = bytemuck::cast_slice(part);
    let mut recv = vec![0f32; n * 4 * bands.len()];
    {
        let s = Partition::new(send, counts, displs);
        let mut r = PartitionMut::new(&mut recv[..], recv_counts, recv_displs);
        world.all_to_all_varcount_into(&s, &mut r);
    }
    let pieces: Vec<&[[f32; 4]]> = recv.chunks(n * 4).map(bytemuck::cast_slice).collect();
    let mut band: Partial = pieces
        .get(front_to_back[0])
        .map_or(Vec::new(), |p| p.to_vec());
    for &j in &front_to_back[1..] {
        over(&mut band, pieces[j]);
    }
    band
}

/// The composited bands, gathered to rank 0 (`None` on the others).
fn gather(world: &impl Communicator, band: &Partial, bands: &[(usize, usize)]) -> Option<Partial> {
    let root = world.process_at_rank(0);
    let send: &[f32] = bytemuck::cast_slice(band);
    if world.rank() != 0 {
        root.gather_varcount_into(send);
        return None;
    }
    let counts: Vec<Count> = bands.iter().map(|b| ((b.1 - b.0) * 4) as Count).collect();
    let displs: Vec<Count> = bands.iter().map(|b| (b.0 * 4) as Count).collect();
    let total = bands.last().map_or(0, |b| b.1);
    let mut image = vec![[0f32; 4]; total];
    {
        let flat: &mut [f32] = bytemuck::cast_slice_mut(&mut image);
        let mut r = PartitionMut::new(flat, counts, displs);
        root.gather_varcount_into_root(send, &mut r);
    }
    Some(image)
}

/// Every rank's time to render its partial image (the last frame), on
/// rank 0 (empty on the others): the frame waits for the slowest.
fn render_times(world: &impl Communicator, ms: f64) -> Vec<f64> {
    let root = world.process_at_rank(0);
    if world.rank() != 0 {
        root.gather_into(&ms);
        return Vec::new();
    }
    let mut all = vec![0f64; world.size() as usize];
    root.gather_into_root(&ms, &mut all[..]);
    all
}

/// The ranks' counters summed on rank 0.
fn total(world: &impl Communicator, s: Stats) -> Stats {
    let mine = [
        s.splats,
        s.sheet_samples,
        s.ray_samples,
        s.pixel_visits,
        s.saturations,
    ];
    let mut sum = [0u64; 5];
    let root = world.process_at_rank(0);
    if world.rank() == 0 {
        root.reduce_into_root(&mine[..], &mut sum[..], SystemOperation::sum());
    } else {
        root.reduce_into(&mine[..], SystemOperation::sum());
    }
    Stats {
        splats: sum[0],
        sheet_samples: sum[1],
        ray_samples: sum[2],
        pixel_visits: sum[3],
        saturations: sum[4],
    }
}
