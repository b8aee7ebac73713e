// The output paths of a command, checked before any work starts (a path
// that turns out unwritable after a long solve wastes the solve and can
// leave half a set of files), and written with their errors reported.
#pragma once

#include <string>

namespace cmg::apps {

/// A directory the command will write into: InputError (naming `what`,
/// e.g. "--output") if it is a file, or neither it nor its nearest existing
/// ancestor is a directory a file can be created in. Writability is tested
/// by creating and removing a scratch file there (access() passes every path
/// for root, and says nothing about read-only or full file systems, /proc);
/// nothing is left behind.
void check_output_directory(const std::string& directory, const std::string& what);
/// A file the command will write: InputError if it is a directory, is not
/// writable, or its folder could not be created (as above).
void check_output_file(const std::string& file, const std::string& what);
/// Writes `text` to `file` (creating its folder) atomically: under a
/// temporary name in the same folder, flushed to disk, then renamed over
/// `file`, so a reader (or a kill at any moment) finds the old or the new
/// file, never a partial one. std::runtime_error naming it if that fails.
void write_text_file(const std::string& file, const std::string& text);
/// Flushes a file or directory to disk (fsync); std::runtime_error on failure.
void sync_path(const std::string& path);

}  // namespace cmg::apps
