//! `mindartc experiment PLAN --emit-slurm DIR [--shards N]`: the scripts that run a plan on a
//! cluster (EXP-29): a Slurm job array with one task per shard, a merge job that waits for
//! all of them (`afterok`), the script that submits both, and the same shard commands as a
//! GNU parallel command file. Runs nothing.

use super::experiment::ExperimentArgs;
use super::{usage_error, write_atomic};
use std::path::{Path, PathBuf};

/// A word for `sh`, single-quoted unless it is plainly safe.
fn sh(word: &str) -> String {
    let safe = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(p))
            .unwrap_or_else(|_| p.to_path_buf())
    }
}

/// The arguments every shard repeats: the plan and the flags that change what runs.
fn common_args(a: &ExperimentArgs) -> Vec<String> {
    let mut v: Vec<String> = vec!["experiment".into()];
    if let Some(p) = &a.plan {
        v.push(sh(&absolute(p).display().to_string()));
    }
    if let Some(p) = &a.program {
        v.push("--program".into());
        v.push(sh(&absolute(p).display().to_string()));
    }
    if let Some(r) = a.runs {
        v.push(format!("--runs {r}"));
    }
    if let Some(s) = a.seed {
        v.push(format!("--seed {s}"));
    }
    if let Some(c) = a.cap {
        v.push(format!("--cap {c}"));
    }
    if a.synthesize {
        v.push("--synthesize".into());
    }
    if let Some(sc) = &a.scenario {
        v.push("--scenario".into());
        // A named scenario stays a name; a file is made absolute like the plan.
        if matches!(sc.as_str(), "paper-fit" | "default") {
            v.push(sc.clone());
        } else {
            v.push(sh(&absolute(Path::new(sc)).display().to_string()));
        }
    }
    for kv in &a.set {
        v.push("--set".into());
        v.push(sh(kv));
    }
    v
}

pub fn emit(a: &ExperimentArgs, dir: &Path) -> u8 {
    let n = a.shards;
    // A plan for any program can resume, so a requeued task skips what it finished.
    let study = a.plan.as_ref().is_some_and(|p| {
        std::fs::read_to_string(p).is_ok_and(|t| mindart_runtime::experiment::study::is_study(&t))
    });
    if let Some(p) = &a.plan {
        if let Err(e) = mindart_lang::source::read_text(p) {
            return usage_error(format!("cannot read {}: {e}", p.display()));
        }
    }
    if let Err(e) = std::fs::create_dir_all(dir.join("logs")) {
        return usage_error(format!("cannot create {}: {e}", dir.display()));
    }
    let out = absolute(&a.out);
    let shards = out.join("shards");
    let merged = out.join("merged");
    let common = common_args(a).join(" ");
    let resume = if study { " --resume" } else { "" };
    let shard_cmd = |k: &str, jobs: &str| {
        format!(
            "\"$MINDARTC\" {common} --shard {k}/{n} --jobs {jobs} --quiet{resume} --out {}/{k}",
            sh(&shards.display().to_string())
        )
    };
    let dirs: Vec<String> = (1..=n)
        .map(|k| sh(&shards.join(k.to_string()).display().to_string()))
        .collect();
    let merge_cmd = format!(
        "\"$MINDARTC\" merge {} --out {}",
        if n <= 16 {
            dirs.join(" ")
        } else {
            format!(
                "$(seq -f {} 1 {n})",
                sh(&format!("{}/%g", shards.display()))
            )
        },
        sh(&merged.display().to_string())
    );
    let logs = absolute(&dir.join("logs"));
    let header = "MINDARTC=\"${MINDARTC:-mindartc}\"\nset -eu\n";
    let shard_sbatch = format!(
        "#!/bin/bash\n\
         # One task per shard of the plan (mindartc experiment --emit-slurm); submit with submit.sh.\n\
         #SBATCH --job-name=mindartc-shard\n\
         #SBATCH --array=1-{n}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={}/shard-%a.out\n\
         {header}\
         {}\n",
        logs.display(),
        shard_cmd("${SLURM_ARRAY_TASK_ID}", "${SLURM_CPUS_PER_TASK:-1}")
    );
    let merge_sbatch = format!(
        "#!/bin/bash\n\
         # Merges the shards once every task of the array succeeded (submit.sh adds afterok).\n\
         #SBATCH --job-name=mindartc-merge\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={}/merge.out\n\
         {header}\
         {merge_cmd}\n",
        logs.display()
    );
    let here = sh(&absolute(dir).display().to_string());
    let submit = format!(
        "#!/bin/sh\n\
         # Submit the shard array, then the merge job, which runs only if every shard succeeded.\n\
         set -eu\n\
         array=$(sbatch --parsable {here}/shard.sbatch)\n\
         sbatch --dependency=afterok:\"${{array%%;*}}\" {here}/merge.sbatch\n"
    );
    let mut parallel = String::new();
    for k in 1..=n {
        parallel.push_str(&shard_cmd(&k.to_string(), "1").replace("\"$MINDARTC\"", "mindartc"));
        parallel.push('\n');
    }
    let files: [(&str, &str, bool); 4] = [
        ("shard.sbatch", &shard_sbatch, true),
        ("merge.sbatch", &merge_sbatch, true),
        ("submit.sh", &submit, true),
        ("parallel.txt", &parallel, false),
    ];
    for (name, text, exec) in files {
        let p = dir.join(name);
        if let Err(e) = write_atomic(&p, text.as_bytes()) {
            return usage_error(format!("cannot write {}: {e}", p.display()));
        }
        #[cfg(unix)]
        if exec {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
        }
        #[cfg(not(unix))]
        let _ = exec;
    }
    println!(
        "wrote {d}/shard.sbatch ({n} shards), {d}/merge.sbatch, {d}/submit.sh and {d}/parallel.txt\n\
         on Slurm:        sh {d}/submit.sh\n\
         on one machine:  parallel -j 8 < {d}/parallel.txt && {}",
        merge_cmd.replace("\"$MINDARTC\"", "mindartc"),
        d = here
    );
    0
}
