// The progress bar: redraws at most ten times a second, with the elapsed time and an ETA.
#include "progress_bar.h"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace xylo::cli {

bool ProgressBar::stderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

void ProgressBar::begin(const std::string& label, uint64_t total) {
    std::lock_guard<std::mutex> lock(mMutex);
    mLabel = label;
    mTotal = total;
    mDone.store(0);
    mLastDrawMs.store(-1000);
    mStart = std::chrono::steady_clock::now();
    mOpen = true;
    if (mDraw && total == 0) std::fprintf(stderr, "%s ...", label.c_str()), std::fflush(stderr);
}

void ProgressBar::advance(uint64_t n) {
    mDone.fetch_add(n, std::memory_order_relaxed);
    if (!mDraw || mTotal == 0) return;
    const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - mStart).count();
    int64_t last = mLastDrawMs.load(std::memory_order_relaxed);
    if (now - last < 100) return;
    if (!mLastDrawMs.compare_exchange_strong(last, now)) return;
    std::unique_lock<std::mutex> lock(mMutex, std::try_to_lock);
    if (lock.owns_lock() && mOpen) draw(false);
}

void ProgressBar::draw(bool final) {
    const uint64_t done = std::min(mDone.load(), mTotal);
    const double fraction = mTotal ? static_cast<double>(done) / static_cast<double>(mTotal) : 1.0;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '-';
    bar[kWidth] = 0;
    char eta[32] = "";
    if (!final && fraction > 0.02) std::snprintf(eta, sizeof eta, ", %.0f s left", elapsed * (1 - fraction) / fraction);
    std::fprintf(stderr, "\r%s [%s] %3.0f%% %.1f s%s   ", mLabel.c_str(), bar, 100 * fraction, elapsed, eta);
    std::fflush(stderr);
}

void ProgressBar::end() {
    std::lock_guard<std::mutex> lock(mMutex);
    if (!mOpen) return;
    mOpen = false;
    if (!mDraw) return;
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
}

}  // namespace xylo::cli
