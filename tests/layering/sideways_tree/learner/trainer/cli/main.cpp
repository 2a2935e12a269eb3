#include "actor/worker.hpp"
int main() { return 0; }
