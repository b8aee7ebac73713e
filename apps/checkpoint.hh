// Checkpoints of a large-deformation run: after every completed load step
// the state the load path carries on (contact::LoadPathState) is written to
// `<dir>/level<L>.checkpoint`, so that a run killed after load step k can
// be resumed (`contactmg run FILE --restart DIR`) and repeat the
// uninterrupted run's arithmetic exactly: every number is stored as a
// hexadecimal float, bit for bit. The file also stores the effective
// configuration (run_config.hh's config_file_text), and a restart from a
// checkpoint of another configuration is refused with the first line that
// differs.
#pragma once

#include <optional>
#include <string>

#include "contact/large_deformation.hh"

namespace cmg::apps {

/// Where a run writes its checkpoints (--checkpoint) and resumes from
/// (--restart); empty: not at all.
struct CheckpointPaths {
  std::string write_dir, restart_dir;
};

/// `<dir>/level<L>.checkpoint`.
std::string checkpoint_file(const std::string& dir, int level);

/// Writes the state atomically (write_text_file: a kill leaves the old or the new checkpoint).
void write_checkpoint(const std::string& dir, int level, const std::string& config_text,
                      const contact::LoadPathState& state);

/// The state stored for `level` in `dir`. Throws InputError naming the file
/// (and line) if it is missing, malformed, of another configuration or of
/// another number of dofs.
contact::LoadPathState read_checkpoint(const std::string& dir, int level, const std::string& config_text, long dofs);

}  // namespace cmg::apps
