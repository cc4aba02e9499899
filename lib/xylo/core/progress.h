// How long work tells how far it is and learns whether to stop. The library reports and never
// draws: a Reporter is passed down (OpenVDB's util::NullInterrupter and pbrt's ProgressReporter
// are the models), and what it does with a report is the caller's — the command line draws a bar
// on a terminal (tools/progress_bar.h), a binding can forward it, a test or a quiet run passes none.
#pragma once

#include <cstdint>
#include <string>

#include "xylo/core/error.h"

namespace xylo {

class Reporter {
public:
    virtual ~Reporter() = default;
    /// A stage of work begins: `total` units (0: one step of unknown length, such as writing a file).
    virtual void begin(const std::string& label, uint64_t total) { (void)label, (void)total; }
    /// `n` more units of the current stage are done. Called from any thread, often: keep it cheap.
    virtual void advance(uint64_t n) { (void)n; }
    /// The current stage is over.
    virtual void end() {}
    /// Whether the work should stop (Ctrl-C). Polled from any thread; the work then throws
    /// Interrupted, leaving nothing half-written.
    virtual bool interrupted() const { return false; }
};

/// Whether `r` (which may be null: nobody listens) asks the work to stop.
inline bool interrupted(const Reporter* r) { return r && r->interrupted(); }
/// Throws Interrupted when `r` asks the work to stop.
inline void throwIfInterrupted(const Reporter* r) {
    if (interrupted(r)) throw Interrupted();
}

/// One stage on a reporter that may be null: begun on construction, ended by finish() or on
/// destruction (an exception's unwinding included), whichever is first.
class Stage {
public:
    Stage(Reporter* reporter, const std::string& label, uint64_t total) : mReporter(reporter) {
        if (mReporter) mReporter->begin(label, total);
    }
    ~Stage() { finish(); }
    Stage(const Stage&) = delete;
    Stage& operator=(const Stage&) = delete;
    void add(uint64_t n = 1) {
        if (mReporter) mReporter->advance(n);
    }
    void finish() {
        if (mReporter) mReporter->end();
        mReporter = nullptr;
    }

private:
    Reporter* mReporter;
};

}  // namespace xylo
