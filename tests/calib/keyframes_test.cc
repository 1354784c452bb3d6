#include "calib/keyframes.h"

#include <gtest/gtest.h>
