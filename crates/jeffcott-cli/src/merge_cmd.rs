//! `jeffcott merge DIR... --out DIR`: join the shards of a sweep (`--shard K/N` runs) into
//! the result of the unsharded run.
//!
//! Checks ([`crate::sweep::merge_plan`]): every directory holds the same sweep (same
//! recorded parameters, columns, cell count and jeffcott version; the error names the
//! differing key), every shard is finished, every cell is present exactly once (the error
//! lists the missing or duplicate cells and the shards that hold them). Then the sweep's
//! own outputs are rebuilt from the merged rows, streamed from the shard files in cell
//! order (never all in memory): for a map `map.csv` (byte-identical to the unsharded run's), `curves.csv`, `map.json` (counts, failures, `sweep.merged_from`) and
//! `map.png` / `map.svg`, plus `map.sweep.json` (the record, without shard).

use crate::map_cmd::MapSpec;
use crate::map_outputs::{MapStream, Provenance};
use crate::out_dir::prepare_plain;
use crate::output::write_atomic;
use crate::sweep::merge_plan;
use clap::Args;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Options of `jeffcott merge`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct MergeArgs {
    /// Shard directories (the --out of each `--shard K/N` run)
    #[arg(required = true, num_args = 1..)]
    pub shards: Vec<PathBuf>,
    /// Output directory of the merged result
    #[arg(long)]
    pub out: PathBuf,
    /// Write over an existing, non-empty output directory (its merge outputs are replaced)
    #[arg(long)]
    pub force: bool,
    /// Skip the pictures (does not change map.csv)
    #[arg(long = "no-plots")]
    pub no_plots: bool,
}

/// Run `jeffcott merge`.
pub fn run(a: &MergeArgs) -> Result<(), String> {
    let t0 = Instant::now();
    let merged = merge_plan(&a.shards)?;
    if a.shards.iter().any(|s| s == &a.out) {
        return Err("--out must not be one of the shard directories".into());
    }
    let files: &[&str] = match merged.name.as_str() {
        "basins" => &["basins.csv", "basins.json", "basins.sweep.json"],
        _ => &["map.csv", "map.json", "curves.csv", "map.sweep.json"],
    };
    prepare_plain(&a.out, a.force, files, &[merged.name.as_str()])?;
    let text = serde_json::to_string_pretty(&merged.record).map_err(|e| e.to_string())?;
    let prov = Provenance {
        sweep: json!({
            "merged_from": a.shards.iter().map(|s| s.display().to_string()).collect::<Vec<_>>(),
        }),
        threads: rayon::current_num_threads(),
        wall_time_s: t0.elapsed().as_secs_f64(),
    };
    match merged.name.as_str() {
        "map" => {
            let spec: MapSpec = serde_json::from_value(merged.record["parameters"].clone())
                .map_err(|e| format!("the recorded map parameters do not read back: {e}"))?;
            // map.csv streamed from the shard files in cell order; only the digest kept.
            let mut stream = MapStream::create(&spec, &a.out)?;
            merged.stream(&mut |_, fields| stream.push_text(fields))?;
            stream.finish(&spec, &a.out, a.no_plots, &prov, None)?;
        }
        "basins" => {
            let spec: crate::basins_cmd::BasinSpec =
                serde_json::from_value(merged.record["parameters"].clone())
                    .map_err(|e| format!("the recorded basins parameters do not read back: {e}"))?;
            let sweep = prov.sweep.clone();
            // A basins grid is small beside a map's: its rows are held for the picture.
            let mut rows = Vec::with_capacity(merged.cells());
            merged.stream(&mut |_, r| {
                rows.push(r.to_vec());
                Ok(())
            })?;
            crate::basins_cmd::write_outputs(
                &spec,
                &rows,
                &a.out,
                a.no_plots,
                sweep,
                prov.wall_time_s,
            )?;
        }
        other => {
            return Err(format!(
                "merge does not know how to finish a '{other}' sweep"
            ))
        }
    }
    write_atomic(
        &a.out.join(format!("{}.sweep.json", merged.name)),
        text.as_bytes(),
    )?;
    eprintln!(
        "jeffcott merge: {} shards, {} cells -> {}",
        a.shards.len(),
        merged.cells(),
        a.out.display()
    );
    Ok(())
}
