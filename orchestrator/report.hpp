#pragma once
// `swarm report DIR`: draws a finished run's plots (DIR/trajectories.png, formation_error.png, altitude.png)
// from its poses.csv, metrics.csv and summary.json, with orchestrator/report/plot_run.py run by Debian's
// /usr/bin/python3 and python3-matplotlib (docs/output.md).
#include <string>

namespace swarm::orchestrator {

struct ReportOptions {
  std::string python;  // default: $SWARM_PYTHON, else /usr/bin/python3
  std::string script;  // default: report_script_path()
};

// The plotting script as the build lays it out: <directory of this executable>/../share/swarm/plot_run.py
// (the build copies orchestrator/report/plot_run.py there, so build/bin/swarm finds build/share/swarm/, and an
// installed bin/swarm finds share/swarm/ the same way).
std::string report_script_path();

// Returns 0 when the three PNGs were written; 2 when DIR lacks a run's files (nothing is drawn); 1 when Python,
// matplotlib or the script fails. Every failure prints one line, "swarm: error: ...", on stderr.
int make_report(const std::string& dir, const ReportOptions& options = {});

}  // namespace swarm::orchestrator
