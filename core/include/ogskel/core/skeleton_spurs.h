// ogskel/core/skeleton_spurs.h: the last clean-up, on the embedded skeleton.
#pragma once

#include <cstdint>
#include <vector>

#include "ogskel/core/reeb_cleanup.h"
#include "ogskel/core/skeleton.h"

namespace ogskel {

// PruneSkeletonSpurs removes, repeatedly, each branch from a junction (degree
// >= 3) to a tip whose tip lies within options.min_reach times the junction's
// radius of the junction. It is PruneSpurs' reach test again, after the
// embedding: there the nodes sit on the medial axis and the radius is the
// inscribed ball's, where PruneSpurs only has the pieces' centroids and
// spreads. That spread is large where a piece is not a round cross-section
// (the L of a frame's corner, where the Reeb graph's first slabs start), and
// those spurs pass PruneSpurs; after the embedding their tip is seen inside the
// junction's ball, i.e. inside the body. The branch's weight and point labels
// go to the junction; node order is kept otherwise. 0 disables.
// `deferred_tips`: skeleton nodes that are the tips of branches PruneSpurs
// left to this test (SpurOptions::defer_thin_limbs). Such a branch is removed
// unless its tip reaches past the junction's ball by more than the tip's own
// inscribed radius, and stands out of it by at least the branch's width
// (twice the median inscribed radius along it): a limb longer than it is
// wide, as the thumb of a fist is and the fist's far end is not.
void PruneSkeletonSpurs(const SpurOptions& options, Skeleton* skeleton,
                        const std::vector<std::uint32_t>& deferred_tips = {});

}  // namespace ogskel
