// The files of one `contactmg run` (XDMF/HDF5 pairs, per-level pairs, the
// report) as one consistent set: a reader, or a run killed at any moment,
// finds the complete set of the previous run or the complete new one, never
// a mix (a new .h5 beside an old .xdmf, new results beside an old report)
// and never a partial file.
//
// Renames of several files cannot be atomic together, so the set is written
// into a run folder of its own and published by one atomic operation:
//
//   out/.NAME.RUNID/           the files of one run (written completely first)
//   out/.NAME.current       -> .NAME.RUNID                (the one switch)
//   out/NAME.xdmf           -> .NAME.current/NAME.xdmf    (stable links,
//   out/NAME.h5             -> .NAME.current/NAME.h5       user-visible names)
//   out/REPORT.json         -> .NAME.current/REPORT.json
//
// publish() flushes the folder to disk, makes sure every stable link exists,
// then replaces .NAME.current by rename(2) of a new symlink (atomic), and
// finally removes links of files the new set no longer has and the folders
// of earlier (or killed) runs. A run that fails before publish() removes its
// folder and leaves the previous set untouched. Limitation: plain files of an
// earlier ContactMG version under the stable names are replaced by links one
// by one (once); two runs with the same name and folder at the same time
// publish in turn (the last one wins), each set stays complete.
#pragma once

#include <string>
#include <vector>

namespace cmg::apps {

/// A fresh run id: UTC time, process id and random bits
/// ("20250101T120000Z-1234-89abcdef"), the same in the report, the .h5 and
/// the .xdmf of one run.
std::string make_run_id();

class OutputSet {
 public:
  /// Creates the run folder directory/.name.run_id/ (and `directory`).
  OutputSet(std::string directory, std::string name, std::string run_id);
  ~OutputSet();  ///< removes the run folder unless it was published
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  const std::string& run_id() const { return run_id_; }
  /// The run folder: writers put the set's files here.
  const std::string& folder() const { return folder_; }
  /// Declares `file_name` (a plain name, no '/') a member of the set: after
  /// publish() it is visible as directory/file_name.
  void add(const std::string& file_name);
  /// Makes the set the visible one (see above). Throws std::runtime_error
  /// naming the path if a step fails before the switch (the old set stays).
  void publish();

 private:
  std::string directory_, name_, run_id_, folder_;
  std::vector<std::string> files_;
  bool published_ = false;
};

}  // namespace cmg::apps
