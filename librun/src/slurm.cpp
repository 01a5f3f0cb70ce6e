#include "lfo/run/slurm.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <sstream>
#include <stdexcept>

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

std::string shell_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_=./:,%@+") == std::string::npos;
    out += (out.empty() ? "" : " ") + (plain ? a : shell_quote(a));
  }
  return out;
}

namespace {
/// Runs a shell line; its stdout (trailing newline cut) and exit status.
std::pair<std::string, int> run_shell(const std::string& line) {
  std::FILE* f = ::popen(line.c_str(), "r");
  if (!f) return {"", -1};
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  const int st = ::pclose(f);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return {out, WIFEXITED(st) ? WEXITSTATUS(st) : -1};
}
}  // namespace

std::pair<std::string, std::string> submit_slurm_jobs(const SlurmJobs& j) {
  const auto [array_id, rc] = run_shell(shell_line(j.array_command));
  if (rc != 0 || array_id.empty()) throw std::runtime_error("sbatch of the array job failed (exit " + std::to_string(rc) + "): " + shell_line(j.array_command));
  std::vector<std::string> gather = j.gather_command;
  for (auto& a : gather)
    if (a == "--dependency=afterok:AFTEROK_JOBID") a = "--dependency=afterok:" + array_id.substr(0, array_id.find(';'));
  const auto [gather_id, rc2] = run_shell(shell_line(gather));
  if (rc2 != 0 || gather_id.empty()) throw std::runtime_error("sbatch of the gather job failed (exit " + std::to_string(rc2) + "): " + shell_line(gather));
  return {array_id, gather_id};
}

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
