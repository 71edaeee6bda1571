#pragma once

/// @file adf.h
/// @brief Umbrella header of the adf core library: GPU-friendly adaptively sampled distance
/// fields after Bastos & Celes 2008.

#include <adf/build/builder.h>
#include <adf/build/octree.h>
#include <adf/core/error.h>
#include <adf/core/progress.h>
#include <adf/core/types.h>
#include <adf/field/analytic.h>
#include <adf/field/distance_field.h>
#include <adf/io/adf_file.h>
#include <adf/io/atomic_file.h>
#include <adf/io/frame_sequence.h>
#include <adf/pack/adf_info.h>
#include <adf/pack/content_digest.h>
#include <adf/pack/pack.h>
#include <adf/pack/packed_adf.h>
#include <adf/pack/perfect_hash.h>
#include <adf/query/continuity.h>
#include <adf/query/query.h>
