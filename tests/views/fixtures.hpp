#pragma once
// The radio fixtures (tests/common/radio_fixtures.hpp) with the renderer's names.
#include "common/radio_fixtures.hpp"
#include "radiomap/render/views.hpp"

namespace fixtures {
using namespace radiomap::render;
}  // namespace fixtures
