// Must NOT compile against io's include view: io may not use protocol (CMake test layer_edges).
#include "protocol/pour.hpp"
