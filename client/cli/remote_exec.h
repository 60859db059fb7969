// remote_exec.h: how `ogskel` runs the commands that talk to an ogskel service.
//
// The gRPC client brings 24 more shared libraries (gRPC, Protobuf, OpenSSL,
// c-ares, RE2, more of Abseil) whose loading and static initialisers cost
// every start about 10 ms, more than a whole run on a small cloud and 4 % of
// the 1M dragon's. So `ogskel` is built without them, and `skeletonize
// --server`, `health` and `server-info` replace the process (execv) with
// `ogskel-remote`, the same command-line tool with the client linked in,
// installed next to it. Arguments, environment, standard streams, process id
// and exit code are those of the original command. Only `ogskel` is built
// with it (OGSKEL_REMOTE_BY_EXEC, client/cli/CMakeLists.txt).
#pragma once

namespace ogskel::cli {

// The name of the program RunInRemoteBinary runs, in ogskel's own directory.
inline constexpr char kRemoteBinaryName[] = "ogskel-remote";

// RememberCommandLine keeps main's argv for RunInRemoteBinary (call it first
// in main; argv must outlive the process, as main's does).
void RememberCommandLine(int argc, char** argv);

// RunInRemoteBinary execs ogskel-remote from the directory of this program's
// own executable with the remembered command line. It returns only when that
// fails: the message names the program it looked for, and kExitFailure.
int RunInRemoteBinary();

}  // namespace ogskel::cli
