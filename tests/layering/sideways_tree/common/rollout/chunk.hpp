#include "common/transport/messages.hpp"
