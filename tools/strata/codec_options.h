// Command-line options shared by the commands that run the codec (encode, bench).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "codec/codec.h"
#include "common/error.h"
#include "layers/layers.h"

namespace strata::cli {

struct CodecFlags {
  int bits = 12;
  double step = 0;
  std::string layers = "auto";
  std::string order = "hier";  // encode and bench alike
  uint32_t gop = 16;
  uint32_t keyframe = 0;
  std::string predictor = "auto";
  int threads = 1;
  double rdo = EncodeOptions{}.rdo_lambda;
  double target_kg = 0;  // --error: search the step (container::search_target_kg) instead of --bits/--step

  void add_to(CLI::App& cmd) {
    cmd.add_option("-q,--bits", bits, "quantization: step = frame-0 bounding-box diagonal / 2^BITS")->check(CLI::Range(1, 30));
    cmd.add_option("--step", step, "absolute quantization step (overrides --bits; 0: from --bits)")->check(CLI::PositiveNumber);
    cmd.add_option("--layers", layers, "number of spatial layers, or auto");
    cmd.add_option("--order", order, "frame order: lopc (I P P ...), lbpc (paper's bi-directional), hier (hierarchical B)")
        ->check(CLI::IsMember({"lopc", "lbpc", "hier"}));
    cmd.add_option("--gop", gop, "group size of --order hier (frames between anchors)")->check(CLI::Range(2, 1024));
    cmd.add_option("--keyframe", keyframe, "intra frame and fresh models every N frames (0: none)");
    cmd.add_option("--predictor", predictor, "predictor of layers > 1: linear, nonlinear, or auto (chosen per layer and frame)")
        ->check(CLI::IsMember({"linear", "nonlinear", "auto"}));
    cmd.add_option("--rdo", rdo, "rate-distortion optimised quantization strength (0: plain rounding); the error bound holds either way")
        ->check(CLI::Range(0.0, 100.0));
    cmd.add_option("--threads", threads, "encoder threads (segments between key frames run in parallel)")->check(CLI::Range(1, 256));
    cmd.add_option("--error", target_kg,
                   "target KG error (percent): the coarsest step whose KG on every compressed primitive is at most this "
                   "(0: none, --bits/--step decide)")
        ->check(CLI::PositiveNumber)
        ->excludes(cmd.get_option("--step"))
        ->excludes(cmd.get_option("--bits"));
  }

  EncodeOptions encode_options() const {
    EncodeOptions o;
    o.bits = bits;
    o.step = step;
    o.group_size = order == "lopc" ? 1 : order == "lbpc" ? 2 : gop;
    o.keyframe_interval = keyframe;
    o.predictor = predictor == "linear" ? PredictorMode::linear : predictor == "nonlinear" ? PredictorMode::patch : PredictorMode::adaptive;
    o.threads = threads;
    o.rdo_lambda = rdo;
    return o;
  }

  DecomposeOptions decompose_options() const {
    DecomposeOptions o;
    if (layers == "auto") {
      o.layer_count = 0;
    } else {
      try {
        o.layer_count = std::stoi(layers);
      } catch (const std::exception&) {
        throw Error("--layers must be a number or auto, got '" + layers + "'");
      }
      require(o.layer_count >= 1 && o.layer_count <= 32, "--layers must be in 1..32");
    }
    return o;
  }
};

}  // namespace strata::cli
