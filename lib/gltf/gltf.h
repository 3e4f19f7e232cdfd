// The gltf module: document model, accessor reading, sequence extraction and writing.
#pragma once

#include "gltf/accessor.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
