#include "interrupt.h"

#include <cstdlib>

namespace tessera::client {
namespace {

std::atomic<bool> g_cancel{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_interrupt(int signal_number) {
    g_signal = signal_number;
    g_cancel.store(true);
}

}  // namespace

InterruptGuard::InterruptGuard() {
    for (int i = 0; i < 2; ++i) {
        struct sigaction action {};
        action.sa_handler = on_interrupt;
        action.sa_flags = SA_RESETHAND;
        sigemptyset(&action.sa_mask);
        ::sigaction(kSignals[i], nullptr, &old_[i]);
        // A signal ignored by our parent (a background job's SIGINT) stays ignored.
        if (old_[i].sa_handler != SIG_IGN) ::sigaction(kSignals[i], &action, nullptr);
    }
}

InterruptGuard::~InterruptGuard() {
    for (int i = 0; i < 2; ++i)
        ::sigaction(kSignals[i], &old_[i], nullptr);
}

const std::atomic<bool>* InterruptGuard::cancel_flag() {
    return &g_cancel;
}

int InterruptGuard::signal() {
    return g_signal;
}

void die_of_signal(int signal_number) {
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    std::_Exit(128 + signal_number);  // only if the signal did not end the process
}

}  // namespace tessera::client
