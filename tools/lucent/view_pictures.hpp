// The pictures of `lucent view` (docs/editing.md "Pictures"): the F/H contact sheet of a model
// (paper Fig. 4), albedo and range maps with colour bars, 2-D profiles at chosen points on one log
// scale (measured vs ours vs SubEdit, Fig. 3), and before/after sheets of an edit. Each returns a
// display-encoded RGB image (write it with PngOptions{8, false}).
#pragma once
#include <string>
#include <vector>

#include "lucent/edit.hpp"
#include "lucent/image.hpp"
#include "lucent/model.hpp"
#include "lucent/sample.hpp"

namespace lucent::cli {

struct ViewPoint {
  int x = 0, y = 0;
};

/// F.t and H.t of channel c, each scaled to its own maximum, labelled; at most `max_terms`.
Image fh_sheet(const Model& m, int c, int max_terms, const std::string& title);
/// A_x and mu_x of the three channels with one colour bar per map.
Image maps_sheet(const Model& m, const std::string& title);
/// Per point a row: the measured profile (when `sample`), then each model's P^_x(d), one log
/// colour scale over 4 decades below the largest value.
Image profiles_sheet(const std::vector<const Model*>& models, const std::vector<std::string>& names,
                     const Sample* sample, const std::vector<ViewPoint>& points, int c);
/// The model lit by vertical stripes of `period` pixels (RGB, exposure so that 1 is `white`).
Image lit_image(const Model& m, int period, double white);
/// Before/after of an edit: albedo and range (channel c) with shared colour bars and the sample
/// lit by stripes, before on the left.
Image before_after_sheet(const Model& before, const Model& after, int c, int period, const std::string& title);

/// Magnification that makes a W x H picture at least `min_side` pixels wide or tall (1..8).
int view_scale(int W, int H, int min_side = 192);

}  // namespace lucent::cli
