// splatrig/pose/roi_crop.h — a rotated region of an image resampled into a model input tensor.
//
// MediaPipe's ImageToTensorCalculator: the ROI (pose_geometry.h) is mapped onto the
// out_width × out_height tensor (pixel centres to pixel centres, crop_to_image_pixels), sampled
// bilinearly, and the 8-bit values scaled linearly from [0, 255] to [range_min, range_max].
#pragma once

#include <span>

#include "splatrig/core/status.h"
#include "splatrig/io/image.h"
#include "splatrig/pose/pose_geometry.h"

namespace splatrig::pose {

enum class BorderMode {
  kZero,       // outside the image reads as black (the detector's letterbox)
  kReplicate,  // outside the image repeats the nearest edge pixel (the landmark crop)
};

struct CropOptions {
  int out_width = 256, out_height = 256;
  float range_min = 0, range_max = 1;  // what pixel values 0 and 255 become
  BorderMode border = BorderMode::kReplicate;
};

// image: RGB (channels 3), validate()d. out: [out_height, out_width, 3] floats, caller-owned.
// kUsage when the image is not RGB, the sizes are not positive or out is the wrong size. Never
// allocates.
Status crop_to_tensor(const io::Image& image, const Roi& roi, const CropOptions& options,
                      std::span<float> out);

// The ROI covering the whole image, centred, square on its long side (the detector's
// keep-aspect-ratio input; the letterbox it implies is square_letterbox(width, height)).
Roi full_image_square_roi(int width, int height);

// An RGB copy of `image` reduced by an integer factor (box filter) so that its long side is
// at most max_side; the image itself when it is already small enough. Landmarks are normalised,
// so results on the reduced image are directly comparable.
io::Image downscale_to_fit(const io::Image& image, int max_side);

}  // namespace splatrig::pose
