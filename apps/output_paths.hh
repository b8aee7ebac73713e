// The output paths of a command, checked before any work starts (a path
// that turns out unwritable after a long solve wastes the solve and can
// leave half a set of files), and written with their errors reported.
#pragma once

#include <string>

namespace cmg::apps {

/// A directory the command will write into: InputError (naming `what`,
/// e.g. "--output") if it is a file, or neither it nor its nearest existing
/// ancestor is a writable directory. Creates nothing: an input error leaves
/// nothing behind.
void check_output_directory(const std::string& directory, const std::string& what);
/// A file the command will write: InputError if it is a directory, is not
/// writable, or its folder could not be created (as above).
void check_output_file(const std::string& file, const std::string& what);
/// Writes `text` to `file` (creating its folder); std::runtime_error naming
/// it if that fails.
void write_text_file(const std::string& file, const std::string& text);

}  // namespace cmg::apps
