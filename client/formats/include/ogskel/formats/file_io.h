// ogskel/formats/file_io.h: writing a whole output file safely.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace ogskel::io {

// WriteFileAtomically replaces `path` with `bytes`, or leaves it as it was:
// the bytes go to a new temporary file in the same directory (".NAME.XXXXXX",
// mode 0666 less the umask), which is renamed over `path` once it is
// complete. On any failure (no space, RLIMIT_FSIZE, a read-only directory)
// the temporary file is removed, the old file is untouched, and the error
// names `path`. A symbolic link at `path` is replaced, not followed.
//
// `path` "-" writes to standard output instead (no atomicity there).
//
// A process with an RLIMIT_FSIZE should ignore SIGXFSZ (the CLI does) to get
// an error here instead of being killed with the temporary file left behind.
absl::Status WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace ogskel::io
