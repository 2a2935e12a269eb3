// Validity of a fixed task on a map: free, distinct starts and goals reachable from them.
#pragma once

#include <string>
#include <vector>

#include "env_server/map/components.hpp"
#include "env_server/map/grid.hpp"

namespace srmt::env {

// One message per problem, in agent order (empty when the task is valid): a start or goal off
// the map or on an obstacle, two agents on one start, or a goal outside the start's connected
// component (unreachable, so the episode could never finish). goals[a] is agent a's goal or
// goal sequence (LMAPF); `components` must be Components(grid).
std::vector<std::string> FindTaskProblems(const Grid& grid, const Components& components,
                                          const std::vector<Pos>& starts,
                                          const std::vector<std::vector<Pos>>& goals);

// Throws std::invalid_argument listing the first problems FindTaskProblems reports.
void CheckTask(const Grid& grid, const Components& components, const std::vector<Pos>& starts,
               const std::vector<std::vector<Pos>>& goals);

}  // namespace srmt::env
