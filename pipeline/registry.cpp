#include "pipeline/registry.h"

namespace rsp::pipeline {

void StageRegistry::add_codec(ArtifactCodec codec) {
  for (const auto& c : codecs_) RSP_ASSERT(c.type != codec.type, "codec registered twice: " << codec.type);
  RSP_ASSERT(codec.save && codec.load, "codec " << codec.type << " needs save and load");
  codecs_.push_back(std::move(codec));
}

void StageRegistry::add_stage(StageDef stage) {
  RSP_ASSERT(!stage.name.empty() && find_stage(stage.name) == nullptr, "bad or duplicate stage name: " << stage.name);
  RSP_ASSERT(stage.options != nullptr, "stage " << stage.name << " has no options table");
  RSP_ASSERT(static_cast<bool>(stage.run), "stage " << stage.name << " has no run function");
  for (const auto& in : stage.inputs) {
    RSP_ASSERT(find_stage(in) != nullptr, "stage " << stage.name << " reads unknown stage " << in);
  }
  codec(stage.output);  // must exist
  stages_.push_back(std::move(stage));
}

const StageDef* StageRegistry::find_stage(const std::string& name) const {
  for (const auto& s : stages_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

int StageRegistry::stage_index(const std::string& name) const {
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    if (stages_[i].name == name) return int(i);
  }
  return -1;
}

std::vector<std::string> StageRegistry::stage_names() const {
  std::vector<std::string> names;
  for (const auto& s : stages_) names.push_back(s.name);
  return names;
}

const ArtifactCodec& StageRegistry::codec(const std::string& type) const {
  for (const auto& c : codecs_) {
    if (c.type == type) return c;
  }
  RSP_ASSERT(false, "no codec for artifact type " << type);
  return codecs_.front();
}

}  // namespace rsp::pipeline
