// A sweep as SLURM jobs (`lfo-sim sweep SPEC --out DIR --slurm`): the array job (data/slurm/
// sweep-array.sbatch with the spec, the folder and the tools' paths filled in; its tasks claim
// runs dynamically) and a gather job that fits the sweep into DIR/fit.csv and DIR/fit.json once
// every task has ended well (afterok). Writing them is pure; submitting calls sbatch.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lfo::run {

struct SlurmJobs {
  std::filesystem::path array_script, gather_script;  ///< DIR/slurm/array.sbatch, DIR/slurm/gather.sbatch
  std::vector<std::string> array_command, gather_command;  ///< sbatch's argv (the gather's dependency: AFTEROK_JOBID)
};

/// The array job's text: the template with SPEC, OUT and LFO_SIM exported after its #SBATCH lines.
std::string slurm_array_script(const std::filesystem::path& spec, const std::filesystem::path& out, const std::filesystem::path& lfo_sim);
/// The gather job's text: lfo-model fit over the sweep, written whole or not at all.
std::string slurm_gather_script(const std::filesystem::path& out, const std::filesystem::path& lfo_model);

/// Writes both scripts into out/slurm/ and returns them with the sbatch commands: `tasks` array
/// tasks of `cpus` CPUs each (--jobs = cpus), then `extra` (the user's sbatch options, split at
/// blanks) on both. BadInput for tasks < 1 or cpus < 1.
SlurmJobs write_slurm_jobs(const std::filesystem::path& spec, const std::filesystem::path& out, const std::filesystem::path& lfo_sim,
                           const std::filesystem::path& lfo_model, int tasks, int cpus, const std::string& extra);

/// Submits the array job, then the gather job afterok it (sbatch on PATH); returns their job ids.
/// std::runtime_error naming the command when sbatch fails.
std::pair<std::string, std::string> submit_slurm_jobs(const SlurmJobs& jobs);

/// argv as one shell line, each word single-quoted where it needs it.
std::string shell_line(const std::vector<std::string>& argv);

/// The template itself (data/slurm/sweep-array.sbatch).
std::string_view slurm_array_template();

}  // namespace lfo::run
