#include "xylo/core/option_name.h"

#include <atomic>

namespace xylo {
namespace {
std::atomic<OptionSpelling> gSpelling{nullptr};
}

void setOptionSpelling(OptionSpelling spelling) { gSpelling.store(spelling, std::memory_order_release); }

std::string option(const std::string& parameter) {
    const OptionSpelling spelling = gSpelling.load(std::memory_order_acquire);
    if (!spelling) return parameter;
    std::string name = spelling(parameter);
    return name.empty() ? parameter : name;
}

}  // namespace xylo
