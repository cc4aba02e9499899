// What a face image shows, before its grain is fitted (`xylo fit --image`): fibre streaks (what
// the grain's fit reads), bands of rings (a ring figure: the layers cut at a slant, whose bands
// a slope fit takes for wavy grain), end grain (the lines across the tree axis are rings), a
// knot (rings closing round a point). docs/model.md "What a face shows" gives the measures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace xylo {

struct FaceSurvey {
    /// The share of the lightness's detail at fine scales (under ~2 px: fibres, pores) against
    /// fine and coarse (2–16 px: bands) together.
    double fineShare = 1;
    /// The coarse structure's lines: their mean lean from the tree axis (degrees, weighted by
    /// coherence²) and their mean coherence².
    double coarseLeanDeg = 0, coarseCoherence = 0;
    /// The mean angle between the coarse lines and the fine streaks at each pixel (degrees,
    /// weighted by both coherences²): bands that cross the fibres.
    double crossDeg = 0;
    double steepFraction = 0;   ///< the fine streaks' share leaning over 45° (the profile's)
    /// A knot: the largest Poincaré index of the coarse line field round a circle of an eighth
    /// of the face (concentric rings give +1), and where (pixels, row 0 at the top).
    double knotIndex = 0;
    int knotCol = -1, knotRow = -1;

    bool endGrain = false, ringBands = false, knot = false;
    /// Fibre streaks are what the face mostly shows: a fit of its grain may be decisive.
    bool grainReadable() const { return !endGrain && !ringBands && !knot; }
    /// "fibre streaks", or what else it shows, e.g. "bands of rings crossing the grain (a ring
    /// figure) and a knot near (120, 80) px".
    std::string shows() const;
};

/// Surveys a grey image (row 0 at the top) whose tree axis points along (axisU, axisV) in image
/// axes (u right, v up, unit); pixels with inside = 0 are left out. `steepFraction` is the
/// structure-tensor profile's share of streaks leaning over 45° from the axis.
FaceSurvey surveyFace(const std::vector<float>& grey, const std::vector<uint8_t>& inside, int width, int height,
                      double axisU, double axisV, double steepFraction);

}  // namespace xylo
