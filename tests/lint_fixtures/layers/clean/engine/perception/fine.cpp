// A GL-free file: the check passes on it.
#include "perception/observer.h"
