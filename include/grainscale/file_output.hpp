// grainscale/file_output.hpp — writing result files (reports, trajectories, decks, exports) so
// that a failure never leaves a half-written file behind.
#pragma once

#include <string>

namespace grainscale {

/// What to do when the target file already exists.
enum class ExistingFile {
  replace,  ///< replace it (atomically: readers see the old or the new content, never a mix)
  refuse,   ///< throw InputError and leave it untouched
};

/// Writes `content` to `path` through a temporary file in the same directory ("<path>.tmp.XXXXXX"),
/// flushed to disk (fsync) and then renamed over `path`. On any failure (missing or read-only
/// directory, disk full, file-size limit, `path` is a directory) the temporary file is removed,
/// an existing `path` is left as it was, and grainscale::Error names the path and the reason
/// (strerror). With ExistingFile::refuse an existing `path` is an InputError (checked again at the
/// rename, so a file created meanwhile is not replaced either).
void write_file_atomically(const std::string& path, const std::string& content,
                           ExistingFile existing = ExistingFile::replace);

/// True when something (a file, a directory, a dangling symbolic link) exists at `path`.
bool path_exists(const std::string& path);

}  // namespace grainscale
