// The table of the field's attributes: one row per grid a bake writes and channel group a
// slice draws.
#include "xylo/config/attributes.h"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

namespace xylo {

namespace {

bool vesselsOn(const LogConfig& c) { return c.vesselsOn(); }
bool raysOn(const LogConfig& c) { return c.raysOn(); }
bool knotsOn(const LogConfig& c) { return c.knotsOn(); }

const std::vector<Attribute>& table() {
    // Built on first use, whatever the order of static initialisation.
    //   name, kind, unit, fog volume, sparse, half allowed, needs gradients, available, requirement,
    //   the WoodSample member it is, clamped to [0, 1]
    static const std::vector<Attribute> rows = {
        {"density", AttributeKind::Scalar, "g/cm3", true, false, true, false, nullptr, "",
         offsetof(WoodSample, densityGcm3), false},
        {"color", AttributeKind::Color, "linear RGB albedo", false, false, true, false, nullptr, "",
         offsetof(WoodSample, color), false},
        {"reflectance", AttributeKind::Scalar, "reflectance in [0, 1]", false, false, true, false, nullptr, "",
         offsetof(WoodSample, reflectance), true},
        {"vessel", AttributeKind::Scalar, "vessel occupancy in [0, 1]", true, true, true, false, vesselsOn,
         "vessels (vessels.kind is \"none\")", offsetof(WoodSample, vessel), true},
        {"fiber", AttributeKind::Direction, "unit fibre direction (world frame)", false, false, true, true, nullptr,
         "", offsetof(WoodSample, fiber), false},
        {"age", AttributeKind::Scalar, "growth time in years", false, false, false, false, nullptr, "",
         offsetof(WoodSample, ageYears), false},
        {"ray", AttributeKind::Scalar, "ray occupancy in [0, 1]", true, true, true, false, raysOn,
         "rays (rays.density_per_mm2 is 0)", offsetof(WoodSample, ray), true},
        {"knot", AttributeKind::Scalar, "knot: 0 clear wood, 1 live, 2 dead", false, true, true, false, knotsOn,
         "knots (knots.placement is \"none\" and no [[knots.branch]] is listed)", offsetof(WoodSample, knot), false},
    };
    return rows;
}

}  // namespace

void Attribute::value(const WoodSample& s, float* out) const {
    const double* v = reinterpret_cast<const double*>(reinterpret_cast<const char*>(&s) + sampleOffset);
    for (int c = 0; c < components(); ++c) out[c] = static_cast<float>(clamp01 ? std::clamp(v[c], 0.0, 1.0) : v[c]);
}

std::string Attribute::channel(int component) const {
    static const char* const suffixes[3][3] = {{"V", "", ""}, {"R", "G", "B"}, {"X", "Y", "Z"}};
    return std::string(name) + "." + suffixes[static_cast<int>(kind)][component];
}

const std::vector<Attribute>& attributeTable() { return table(); }

const Attribute* findAttribute(std::string_view name) {
    for (const Attribute& a : table())
        if (name == a.name) return &a;
    return nullptr;
}

const Attribute& attribute(std::string_view name) {
    const Attribute* a = findAttribute(name);
    if (!a) throw std::logic_error("no attribute named " + std::string(name));
    return *a;
}

std::string attributeNames() {
    std::string all;
    for (const Attribute& a : table()) all += (all.empty() ? "" : ", ") + std::string(a.name);
    return all;
}

std::vector<const Attribute*> defaultAttributes(const LogConfig& config) {
    std::vector<const Attribute*> out;
    for (const Attribute& a : table())
        if (a.availableIn(config)) out.push_back(&a);
    return out;
}

}  // namespace xylo
