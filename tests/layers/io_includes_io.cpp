// Must compile against io's include view: the control of the test above.
#include "io/scenario.hpp"
