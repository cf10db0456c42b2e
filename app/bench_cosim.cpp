// Measures, in one run on this host only (127.0.0.1 and shared memory):
//  1. raw UDP ping-pong between two processes: the floor;
//  2. the step topics' round trip (PlantState -> StabilizerOutput) with
//     stabnet's QoS, process to process and between threads, no plant work;
//  3. the full lockstep (plant integration + CPSS), embedded and process to
//     process.
// Every loop is bounded in count and by receive timeouts.
#include "app/bench_cosim.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <cstdio>
#include <iostream>
#include <thread>

#include "services/plant_service.h"
#include "services/run_controller.h"
#include "services/stabilizer_service.h"

namespace stabnet::app {

namespace {

// Ends a child process within a bounded time: SIGTERM (unless it should end
// by itself), up to 10 s of waiting, then SIGKILL. The bench never hangs on a
// child that does not stop.
void reap(pid_t child, bool terminate = true) {
    if (child <= 0) return;
    if (terminate) ::kill(child, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(terminate ? 10 : 60);
    while (std::chrono::steady_clock::now() < deadline) {
        if (::waitpid(child, nullptr, WNOHANG) == child) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
}

using Clock = std::chrono::steady_clock;
constexpr int kDomain = 29;

services::dds::ConnectionSettings benchSettings(const std::string& partition) {
    services::dds::ConnectionSettings s;
    s.domainId = kDomain;
    s.partition = partition;
    s.localOnly = true;
    return s;
}

int udpSocket(uint16_t port) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) throw std::runtime_error("udp bind failed");
    timeval tv{1, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    return fd;
}

void udpSend(int fd, uint16_t port, const char* buf, std::size_t n) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::sendto(fd, buf, n, 0, reinterpret_cast<sockaddr*>(&a), sizeof(a));
}

// Round trips per second of a 128-byte datagram between two processes.
double udpPingPong(int n) {
    const uint16_t pingPort = 47611, pongPort = 47612;
    const pid_t child = ::fork();
    if (child == 0) {
        const int fd = udpSocket(pongPort);
        char buf[128];
        for (int i = 0; i < n; ++i) {
            if (::recv(fd, buf, sizeof(buf), 0) <= 0) break;
            udpSend(fd, pingPort, buf, sizeof(buf));
        }
        ::_exit(0);
    }
    const int fd = udpSocket(pingPort);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    char buf[128] = {0};
    int done = 0;
    const auto t0 = Clock::now();
    for (; done < n; ++done) {
        udpSend(fd, pongPort, buf, sizeof(buf));
        if (::recv(fd, buf, sizeof(buf), 0) <= 0) break;
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    ::close(fd);
    reap(child);
    return done / s;
}

// Answers n plant states with stabilizer outputs, from the reader's handler
// as the stabilizer service does: the transport only.
void ddsEcho(const services::dds::ConnectionSettings& settings, int n) {
    services::dds::Participant p(settings, "bench-echo");
    services::dds::Reader<cosim::PlantState, cosim::PlantStatePubSubType> in(p, services::topic::kPlantState,
                                                                              settings.lockstepReaderProfile());
    services::dds::Writer<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> out(p, services::topic::kStabilizerOutput, "step_writer");
    std::mutex m;
    std::condition_variable cv;
    cosim::PlantState st;
    cosim::StabilizerOutput o;
    o.run_id("bench");
    o.stabilizer_id("echo");
    int answered = 0;
    in.setHandler([&] {
        std::lock_guard<std::mutex> lock(m);
        while (in.take(st)) {
            o.step(st.step());
            o.upss_pu(st.dw_pu());
            out.write(o);
            if (++answered >= n) cv.notify_all();
        }
    });
    {
        std::unique_lock<std::mutex> lock(m);
        const auto deadline = Clock::now() + std::chrono::seconds(120);
        while (answered < n && Clock::now() < deadline && !services::stopRequested())
            cv.wait_for(lock, std::chrono::milliseconds(100));
    }
    in.setHandler({});
}

// Round trips per second: the next state is written from the handler that
// takes the answer, as the plant service does (one thread drives at a time;
// a call re-entered from inside write() only counts the answer).
double ddsPingPong(const std::string& partition, int n, bool otherProcess) {
    const auto settings = benchSettings(partition);
    pid_t child = -1;
    std::thread echoThread;
    if (otherProcess) {
        child = ::fork();  // before this process creates any DDS entity
        if (child == 0) {
            ddsEcho(settings, n);
            ::_exit(0);
        }
    } else {
        echoThread = std::thread([&] { ddsEcho(settings, n); });
    }
    double rate = 0.0;
    {
        services::dds::Participant p(settings, "bench-plant");
        services::dds::Writer<cosim::PlantState, cosim::PlantStatePubSubType> out(p, services::topic::kPlantState, "step_writer");
        services::dds::Reader<cosim::StabilizerOutput, cosim::StabilizerOutputPubSubType> in(
            p, services::topic::kStabilizerOutput, settings.lockstepReaderProfile());
        const auto matchDeadline = Clock::now() + std::chrono::seconds(10);
        while ((out.matchedReaders() < 1 || in.matchedWriters() < 1) && Clock::now() < matchDeadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        std::mutex m;
        std::condition_variable cv;
        cosim::PlantState st;
        st.run_id("bench");
        cosim::StabilizerOutput o;
        bool driving = false;
        std::uint64_t published = 0, answered = 0;
        const auto total = static_cast<std::uint64_t>(n);
        // As the plant service: take before locking m (the reader's lock
        // comes first), write with m released.
        auto driveLocked = [&](std::unique_lock<std::mutex>& lock) {
            while (answered == published && published < total) {
                st.step(published++);
                lock.unlock();
                out.write(st);
                lock.lock();
            }
            driving = false;
            if (answered >= total) cv.notify_all();
        };
        in.setHandler([&] {
            std::uint64_t got = 0;
            std::uint64_t last = 0;
            while (in.take(o)) {
                ++got;
                last = o.step();
            }
            std::unique_lock<std::mutex> lock(m);
            if (got > 0 && last == answered) ++answered;
            if (!driving) {
                driving = true;
                driveLocked(lock);
            }
        });
        const auto t0 = Clock::now();
        {
            std::unique_lock<std::mutex> lock(m);
            driving = true;
            driveLocked(lock);
            const auto deadline = Clock::now() + std::chrono::seconds(120);
            while (answered < total && Clock::now() < deadline && !services::stopRequested())
                cv.wait_for(lock, std::chrono::milliseconds(100));
            rate = static_cast<double>(answered) / std::chrono::duration<double>(Clock::now() - t0).count();
        }
        in.setHandler({});
    }
    if (otherProcess) {
        reap(child);
    } else {
        echoThread.join();
    }
    return rate;
}

// Full lockstep steps per second (plant integration + CPSS), from the
// first state to the last as the controller sees them.
double fullLockstep(const plant::Scenario& sc, const std::string& partition, bool otherProcesses,
                    const std::string& stabnetExe) {
    const auto s = benchSettings(partition);
    std::vector<pid_t> children;
    std::unique_ptr<services::PlantService> plantService;
    std::unique_ptr<services::StabilizerService> stabilizerService;
    std::thread a, b;
    if (otherProcesses) {
        const std::string domain = std::to_string(kDomain);
        for (const char* role : {"plant", "stabilizer"}) {
            const pid_t c = ::fork();
            if (c == 0) {
                if (std::string(role) == "plant")
                    ::execl(stabnetExe.c_str(), stabnetExe.c_str(), "plant", "--once", "--local", "--domain", domain.c_str(),
                            "--partition", partition.c_str(), "--id", "bench-plant", static_cast<char*>(nullptr));
                else
                    ::execl(stabnetExe.c_str(), stabnetExe.c_str(), "stabilizer", "--kind", "cpss", "--once", "--local",
                            "--domain", domain.c_str(), "--partition", partition.c_str(), "--id", "bench-cpss",
                            static_cast<char*>(nullptr));
                ::_exit(127);
            }
            children.push_back(c);
        }
    } else {
        plantService = std::make_unique<services::PlantService>(s, "bench-plant-embedded");
        stabilizerService = std::make_unique<services::StabilizerService>(s, "bench-cpss-embedded", "cpss");
        a = std::thread([&] { plantService->serve(true); });
        b = std::thread([&] { stabilizerService->serve(true); });
    }
    services::RunReport r;
    {
        services::RunController controller(s, "bench-controller");
        r = controller.execute(sc, "bench-" + partition, nullptr);
    }
    if (a.joinable()) a.join();
    if (b.joinable()) b.join();
    for (pid_t c : children) reap(c, false);
    return static_cast<double>(r.steps) / r.lockstepWallS;
}

double directLockstep(const plant::Scenario& sc) {
    const auto t0 = Clock::now();
    const auto r = services::runDirect(sc, nullptr);
    (void)r;
    const double steps = sc.simulation.tEndS / sc.cosim.exchangeStepS;
    return steps / std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

int benchCosim(const std::string& stabnetExe, const std::string& scenarioFile, double tEndS, int n) {
    plant::Scenario sc = plant::loadScenario(scenarioFile);
    // Long enough that the run's start and end (and the recorder's 1 ms
    // polling) are a small part of the measured time.
    sc.simulation.tEndS = tEndS;
    const std::string tag = std::to_string(::getpid());
    std::printf("stabnet bench cosim: %d round trips per transport measurement, scenario %s (%g steps of %g s)\n", n,
                sc.name.c_str(), sc.simulation.tEndS / sc.cosim.exchangeStepS, sc.cosim.exchangeStepS);
    const double udp = udpPingPong(n);
    const double ddsProc = ddsPingPong("bench-pp-" + tag, n, true);
    const double ddsThread = ddsPingPong("bench-pt-" + tag, n, false);
    const double direct = directLockstep(sc);
    const double lockEmbedded = fullLockstep(sc, "bench-le-" + tag, false, stabnetExe);
    const double lockProc = fullLockstep(sc, "bench-lp-" + tag, true, stabnetExe);
    auto us = [](double rate) { return 1e6 / rate; };
    std::printf("\n%-58s %12s %12s %10s\n", "measurement", "per second", "round trip", "vs UDP");
    auto row = [&](const char* what, double rate) {
        std::printf("%-58s %12.0f %9.1f us %9.2fx\n", what, rate, us(rate), us(rate) / us(udp));
    };
    row("raw UDP ping-pong, process to process (the floor)", udp);
    row("DDS step topics ping-pong, process to process", ddsProc);
    row("DDS step topics ping-pong, threads in one process", ddsThread);
    row("lockstep with plant + CPSS, in-process (no DDS)", direct);
    row("lockstep with plant + CPSS, embedded (DDS, threads)", lockEmbedded);
    row("lockstep with plant + CPSS, process to process (DDS)", lockProc);
    return 0;
}

}  // namespace stabnet::app
