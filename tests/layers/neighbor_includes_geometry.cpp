// Must NOT compile against neighbor's include view: neighbor knows core alone.
#include "geometry/body.hpp"
