// commands.h: the ogskel commands. Each takes the words after its name and
// returns the process exit code (0 ok, 1 failure, 2 usage error).
#pragma once

#include <string>
#include <vector>

#include "ogskel/core/skeleton.h"
#include "ogskel/synthetic/shapes.h"

namespace ogskel::cli {

struct Command {
  const char* name;
  const char* summary;  // one line for `ogskel --help`
  const char* help;     // full text for `ogskel CMD --help`
  int (*run)(const std::vector<std::string>& args);
};

int RunSkeletonize(const std::vector<std::string>& args);
int RunRender(const std::vector<std::string>& args);
int RunInfo(const std::vector<std::string>& args);
int RunGenerate(const std::vector<std::string>& args);
#if defined(OGSKEL_WITH_SERVICE) || defined(OGSKEL_REMOTE_BY_EXEC)
// With the client (cmd_remote.cpp), or in `ogskel` by exec (main.cpp).
int RunHealth(const std::vector<std::string>& args);
int RunServerInfo(const std::vector<std::string>& args);
#endif
extern const char kHealthHelp[];
extern const char kServerInfoHelp[];

// The skeletonize help lists the core's options from the option table.
const char* SkeletonizeHelp();
extern const char kRenderHelp[];
extern const char kInfoHelp[];
extern const char kGenerateHelp[];

// All commands, in the order `ogskel --help` lists them.
const std::vector<Command>& Commands();

// TruthToSkeleton turns ground-truth polylines into a skeleton graph: one node
// per polyline vertex, vertices that coincide (closed curves, curves meeting
// at a junction) merged, one edge per polyline segment. Radii are 0.
Skeleton TruthToSkeleton(const synthetic::GroundTruth& truth);

}  // namespace ogskel::cli
