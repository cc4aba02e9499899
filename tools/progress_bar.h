// The command line's Reporter: a progress bar on stderr when it is a terminal (and not --quiet),
// "writing x.vdb ..." for a stage of unknown length, and Ctrl-C's flag as the request to stop.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include "xylo/core/progress.h"

namespace xylo::cli {

class ProgressBar : public Reporter {
public:
    /// @param draw  draw at all (the commands pass: stderr is a terminal and not --quiet)
    explicit ProgressBar(bool draw) : mDraw(draw) {}
    ~ProgressBar() override { end(); }
    /// From now on, `flag` (the signal handler's, interrupt.h) set means stop.
    void watch(const std::atomic<bool>* flag) { mFlag = flag; }

    void begin(const std::string& label, uint64_t total) override;
    void advance(uint64_t n) override;
    void end() override;
    bool interrupted() const override { return mFlag && mFlag->load(std::memory_order_relaxed); }

    /// True when stderr is a terminal.
    static bool stderrIsTerminal();

private:
    void draw(bool final);

    bool mDraw;
    const std::atomic<bool>* mFlag = nullptr;
    std::string mLabel;
    uint64_t mTotal = 0;
    std::atomic<uint64_t> mDone{0};
    std::atomic<int64_t> mLastDrawMs{-1000};
    std::mutex mMutex;
    std::chrono::steady_clock::time_point mStart;
    bool mOpen = false;
};

}  // namespace xylo::cli
