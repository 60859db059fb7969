#include "ogskel/core/run_control.h"

namespace ogskel {

std::string_view PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kValidate: return "validate";
    case Phase::kOctree: return "octree";
    case Phase::kGraph: return "graph";
    case Phase::kReduce: return "reduce";
    case Phase::kRefine: return "refine";
  }
  return "unknown";
}

}  // namespace ogskel
