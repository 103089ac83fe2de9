// Generated test meshes live in core/mesh_generators.h (also used by benchmarks).
#pragma once
#include "core/mesh_generators.h"
