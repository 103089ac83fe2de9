// Typed artifacts passed between stages, and the codecs that store them in the cache.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"

namespace rsp::pipeline {

struct Artifact {
  virtual ~Artifact() = default;
};

template <class T>
struct ArtifactOf : Artifact {
  explicit ArtifactOf(T v) : value(std::move(v)) {}
  T value;
};

using ArtifactPtr = std::shared_ptr<const Artifact>;

template <class T>
ArtifactPtr make_artifact(T value) {
  return std::make_shared<const ArtifactOf<T>>(std::move(value));
}

// The value inside an artifact; throws Error(internal) if the artifact holds another type.
template <class T>
const T& artifact_value(const ArtifactPtr& artifact, const std::string& what) {
  auto typed = std::dynamic_pointer_cast<const ArtifactOf<T>>(artifact);
  RSP_ASSERT(typed != nullptr, "artifact " << what << " has an unexpected type");
  return typed->value;
}

// How one artifact type is stored in a cache entry directory (deterministic bytes).
struct ArtifactCodec {
  std::string type;  // "Mesh", later "FeatureMesh", "FrameField", ...
  int version = 1;   // bump when the file format changes (it is part of every cache key)
  // Writes the artifact's files into the existing empty directory `dir`; returns the file names.
  std::function<std::vector<std::string>(const Artifact&, const std::string& dir)> save;
  // Reads the files back; throws Error on malformed content (the entry is then recomputed).
  std::function<ArtifactPtr(const std::string& dir)> load;
  // Optional: writes the artifact as the pipeline's final output file (e.g. a mesh in user units).
  std::function<void(const Artifact&, const std::string& path)> write_output;
};

}  // namespace rsp::pipeline
