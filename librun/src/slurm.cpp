#include "lfo/run/slurm.hpp"

#include <sstream>

#include "lfo/run/folder.hpp"
#include "lfo/sim/io/files.hpp"
#include "slurm_template.hpp"  // generated: kSlurmArrayTemplate

namespace lfo::run {

namespace fs = std::filesystem;

namespace {
/// A value for a shell: single-quoted, ' as '\''.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

std::string_view slurm_array_template() { return kSlurmArrayTemplate; }

std::string slurm_array_script(const fs::path& spec, const fs::path& out, const fs::path& lfo_sim) {
  const std::string t(kSlurmArrayTemplate);
  // After the last #SBATCH line (sbatch reads directives only before the first command).
  std::size_t at = 0;
  for (std::size_t p = t.find("\n#SBATCH"); p != std::string::npos; p = t.find("\n#SBATCH", p + 1)) at = t.find('\n', p + 1) + 1;
  const std::string exports = "# Filled in by lfo-sim sweep --slurm:\nexport SPEC=" + shell_quote(fs::absolute(spec).string()) +
                              " OUT=" + shell_quote(fs::absolute(out).string()) + " LFO_SIM=" + shell_quote(fs::absolute(lfo_sim).string()) + "\n";
  return t.substr(0, at) + exports + t.substr(at);
}

std::string slurm_gather_script(const fs::path& out, const fs::path& lfo_model) {
  const std::string o = shell_quote(fs::absolute(out).string()), m = shell_quote(fs::absolute(lfo_model).string());
  return "#!/bin/bash\n"
         "# The gather job of lfo-sim sweep --slurm: once every array task has ended well (afterok), the\n"
         "# fit over the sweep (lfo-model fit: one row per point) into OUT/fit.csv and OUT/fit.json.\n"
         "#SBATCH --job-name=lfo-gather\n"
         "#SBATCH --cpus-per-task=1\n"
         "set -euo pipefail\n"
         "OUT=" + o + "\nMODEL=" + m + "\n"
         "\"$MODEL\" fit \"$OUT\" --csv > \"$OUT/.fit.csv.tmp\" && mv \"$OUT/.fit.csv.tmp\" \"$OUT/fit.csv\"\n"
         "\"$MODEL\" fit \"$OUT\" --json > \"$OUT/.fit.json.tmp\" && mv \"$OUT/.fit.json.tmp\" \"$OUT/fit.json\"\n"
         "echo \"lfo-gather: $OUT/fit.csv and $OUT/fit.json written, $(date -u +%FT%TZ)\"\n";
}

SlurmJobs write_slurm_jobs(const fs::path& spec, const fs::path& out, const fs::path& lfo_sim, const fs::path& lfo_model, int tasks,
                           int cpus, const std::string& extra) {
  if (tasks < 1) throw BadInput("--slurm-tasks " + std::to_string(tasks) + ": allowed an integer ≥ 1");
  if (cpus < 1) throw BadInput("--jobs " + std::to_string(cpus) + ": allowed an integer ≥ 1");
  const fs::path dir = fs::absolute(out) / "slurm";
  fs::create_directories(dir);
  SlurmJobs j;
  j.array_script = dir / "array.sbatch", j.gather_script = dir / "gather.sbatch";
  lfo::sim::io::write_file_atomic(j.array_script, slurm_array_script(spec, out, lfo_sim));
  lfo::sim::io::write_file_atomic(j.gather_script, slurm_gather_script(out, lfo_model));
  fs::permissions(j.array_script, fs::perms::owner_exec, fs::perm_options::add);
  fs::permissions(j.gather_script, fs::perms::owner_exec, fs::perm_options::add);
  std::vector<std::string> user;
  std::istringstream in(extra);
  for (std::string w; in >> w;) user.push_back(w);
  j.array_command = {"sbatch", "--parsable", "--array=0-" + std::to_string(tasks - 1), "--cpus-per-task=" + std::to_string(cpus),
                     "--output=" + (dir / "task-%A_%a.log").string(), "--chdir=" + fs::absolute(out).string()};
  j.array_command.insert(j.array_command.end(), user.begin(), user.end());
  j.array_command.push_back(j.array_script.string());
  j.gather_command = {"sbatch", "--parsable", "--dependency=afterok:AFTEROK_JOBID", "--output=" + (dir / "gather-%j.log").string()};
  j.gather_command.insert(j.gather_command.end(), user.begin(), user.end());
  j.gather_command.push_back(j.gather_script.string());
  return j;
}

}  // namespace lfo::run
