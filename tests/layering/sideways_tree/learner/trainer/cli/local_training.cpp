#include "actor/worker.hpp"
int Train() { return 2; }
