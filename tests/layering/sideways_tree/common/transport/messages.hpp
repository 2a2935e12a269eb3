#include "common/rollout/chunk.hpp"
