#include "watchdog.h"

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <map>
#include <thread>

namespace tessera::server {

// Every timer operation runs on the io_context's one thread (posted there), since an Asio
// timer may not be used from two threads at once.
struct Watchdog::Impl {
    boost::asio::io_context io;
    boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work{
        io.get_executor()};
    std::map<Ticket, std::unique_ptr<boost::asio::steady_timer>> timers;  // io thread only
    std::atomic<Ticket> next{1};
    std::thread thread{[this] { io.run(); }};
};

Watchdog::Watchdog() : impl_(std::make_unique<Impl>()) {}

Watchdog::~Watchdog() {
    boost::asio::post(impl_->io, [impl = impl_.get()] {
        impl->timers.clear();  // cancels them: their handlers see operation_aborted
        impl->work.reset();
    });
    impl_->thread.join();
}

Watchdog::Ticket Watchdog::arm(std::chrono::steady_clock::duration after,
                               std::function<void()> fire) {
    const Ticket ticket = impl_->next++;
    boost::asio::post(impl_->io, [impl = impl_.get(), ticket, after, fire = std::move(fire)] {
        auto timer = std::make_unique<boost::asio::steady_timer>(impl->io, after);
        timer->async_wait([impl, ticket, fire](const boost::system::error_code& error) {
            if (error) return;  // disarmed
            impl->timers.erase(ticket);
            fire();
        });
        impl->timers.emplace(ticket, std::move(timer));
    });
    return ticket;
}

void Watchdog::disarm(Ticket ticket) {
    boost::asio::post(impl_->io, [impl = impl_.get(), ticket] { impl->timers.erase(ticket); });
}

}  // namespace tessera::server
