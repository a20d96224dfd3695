// Fixture for the engine layer check: perception must not include the virtual Kinect.
#include "synth/hand_model.h"
