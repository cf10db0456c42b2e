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

#include <algorithm>
#include <cmath>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

#include "config/scenario.h"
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

// How long either side of the DDS ping-pong waits for the next round trip
// before it gives up (the step readers are best effort: a lost sample
// stalls a ping-pong that has no retransmission). The echo's wait also
// covers the pinging side's discovery (up to 10 s).
constexpr auto kPingStall = std::chrono::seconds(2);
constexpr auto kEchoIdle = std::chrono::seconds(15);

// Waits on cv (lock held) until count reaches target, or count has not moved
// for `idle`, or a stop is requested. The handlers notify only at the end,
// so progress is looked at every 100 ms.
template <class Count>
void waitWhileProgressing(std::unique_lock<std::mutex>& lock, std::condition_variable& cv, const Count& count,
                          Count target, Clock::duration idle) {
    Count seen = count;
    auto lastProgress = Clock::now();
    while (count < target && Clock::now() - lastProgress < idle && !services::stopRequested()) {
        cv.wait_for(lock, std::chrono::milliseconds(100));
        if (count != seen) {
            seen = count;
            lastProgress = Clock::now();
        }
    }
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
        // Ends when n are answered, or when nothing has come for kEchoIdle
        // (the pinging side failed, or gave up on a lost sample).
        std::unique_lock<std::mutex> lock(m);
        waitWhileProgressing(lock, cv, answered, n, kEchoIdle);
    }
    in.setHandler({});
}

// Round trips per second: the next state is written from the handler that
// takes the answer, as the plant service does (one thread drives at a time;
// a call re-entered from inside write() only counts the answer).
// The other process is this program again (`stabnet bench echo`, hidden),
// started afresh: a fork of a process that has had Fast DDS participants
// (an earlier repetition) inherits their state without their threads.
double ddsPingPong(const std::string& partition, int n, bool otherProcess, const std::string& stabnetExe) {
    const auto settings = benchSettings(partition);
    pid_t child = -1;
    std::thread echoThread;
    if (otherProcess) {
        const std::string count = std::to_string(n);
        child = ::fork();
        if (child == 0) {
            ::execl(stabnetExe.c_str(), stabnetExe.c_str(), "bench", "echo", "--partition", partition.c_str(),
                    "--round-trips", count.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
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
        while ((out.matchedReaders() < 1 || in.matchedWriters() < 1) && Clock::now() < matchDeadline &&
               !services::stopRequested())
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        const bool matched = out.matchedReaders() >= 1 && in.matchedWriters() >= 1;
        if (!matched) std::fprintf(stderr, "stabnet bench cosim: the DDS echo did not match within 10 s\n");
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
        if (matched) {
            std::unique_lock<std::mutex> lock(m);
            driving = true;
            driveLocked(lock);
            waitWhileProgressing(lock, cv, answered, total, kPingStall);
            // Only a complete ping-pong is a measurement.
            if (answered == total) rate = static_cast<double>(answered) / std::chrono::duration<double>(Clock::now() - t0).count();
            else std::fprintf(stderr, "stabnet bench cosim: the DDS ping-pong stalled after %llu of %llu round trips\n",
                              static_cast<unsigned long long>(answered), static_cast<unsigned long long>(total));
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
double fullLockstep(const config::Scenario& sc, const std::string& partition, bool otherProcesses,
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
        auto inProcess = s;
        inProcess.heartbeat = false;  // services in this process die with it (ConnectionSettings::heartbeat)
        plantService = std::make_unique<services::PlantService>(inProcess, "bench-plant-embedded");
        stabilizerService = std::make_unique<services::StabilizerService>(inProcess, "bench-cpss-embedded", "cpss");
        a = std::thread([&] { plantService->serve(true); });
        b = std::thread([&] { stabilizerService->serve(true); });
    }
    services::RunReport r;
    try {
        services::RunController controller(s, "bench-controller");
        r = controller.execute(sc, "bench-" + partition, nullptr);
    } catch (const std::exception& e) {
        // A failed measurement, not a crash: the embedded services are
        // stopped and joined (then the stop flag is put back as it was, a
        // signal's stays), the service processes ended.
        std::fprintf(stderr, "stabnet bench cosim: lockstep %s: %s\n", otherProcesses ? "process to process" : "embedded",
                     e.what());
        const bool signalled = services::stopRequested();
        services::stopRequested() = true;
        if (a.joinable()) a.join();
        if (b.joinable()) b.join();
        services::stopRequested() = signalled;
        for (pid_t c : children) reap(c, true);
        return 0.0;
    }
    if (a.joinable()) a.join();
    if (b.joinable()) b.join();
    for (pid_t c : children) reap(c, false);
    return static_cast<double>(r.steps) / r.lockstepWallS;
}

// What a run costs beyond its steps over DDS: the cycle of PREPARE, READY,
// START, the record, the result and the stabilizer's events, for runs so
// short (a few steps) that the cycle is nearly all of it. Embedded services
// serve `runs` runs in turn for one controller, as the orchestrator's
// workers do (its CPSS tuning and training run hundreds of runs); returned
// as milliseconds per run, from the first run's start to the last one's end.
double embeddedRunCycleMs(const config::Scenario& shortRun, const std::string& partition, int runs) {
    auto inProcess = benchSettings(partition);
    inProcess.heartbeat = false;  // services in this process die with it
    services::PlantService plant(inProcess, "bench-plant-cycle");
    services::StabilizerService stabilizer(inProcess, "bench-cpss-cycle", "cpss");
    std::thread a([&] { plant.serve(false); });
    std::thread b([&] { stabilizer.serve(false); });
    // serve(false) ends on the process's stop flag: raised to end them, then
    // put back as it was (a signal caught meanwhile stays).
    auto stopServices = [&] {
        const bool signalled = services::stopRequested().exchange(true);
        a.join();
        b.join();
        services::stopRequested() = signalled;
    };
    double ms = 0.0;
    try {
        services::RunController controller(inProcess, "bench-cycle-controller");
        controller.execute(shortRun, "bench-cycle-warm-up", nullptr);  // discovery and first-run costs are not the cycle's
        const auto t0 = Clock::now();
        int done = 0;
        for (; done < runs && !services::stopRequested(); ++done)
            controller.execute(shortRun, "bench-cycle-" + std::to_string(done), nullptr);
        if (done > 0) ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / done;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "stabnet bench cosim: run cycle: %s\n", e.what());
        ms = 0.0;
    }
    stopServices();
    return ms;
}

double directRunMs(const config::Scenario& shortRun, int runs) {
    const auto t0 = Clock::now();
    for (int i = 0; i < runs; ++i) services::runDirect(shortRun, nullptr);
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / runs;
}

double directLockstep(const config::Scenario& sc) {
    const auto t0 = Clock::now();
    const auto r = services::runDirect(sc, nullptr);
    (void)r;
    const double steps = sc.simulation.tEndS / sc.cosim.exchangeStepS;
    return steps / std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

int benchCosim(const std::string& stabnetExe, const std::string& scenarioFile, double tEndS, int n, int repetitions) {
    config::Scenario sc = config::loadScenario(scenarioFile);
    // Long enough that the run's start and end (and the recorder's 1 ms
    // polling) are a small part of the measured time.
    sc.simulation.tEndS = tEndS;
    // The services run the scenario's text, not this structure: written anew,
    // or they would run the file's own end (cosim_cpss_a: 1,500 steps, not
    // the 6,000 this header announces; before 2026-12-18 they did).
    sc.text = config::emitYaml(config::toYaml(sc));
    const std::string tag = std::to_string(::getpid());
    std::printf("stabnet bench cosim: %d round trips per transport measurement, scenario %s (%g steps of %g s), "
                "%d repetition%s\n",
                n, sc.name.c_str(), sc.simulation.tEndS / sc.cosim.exchangeStepS, sc.cosim.exchangeStepS, repetitions,
                repetitions == 1 ? "" : "s");
    // The six measurements in turn, repetition after repetition, so that a
    // slow moment of a shared machine falls on all of them alike; each is
    // reported as its median over the repetitions, with the range.
    enum { Udp, DdsProc, DdsThread, Direct, LockEmbedded, LockProc, Count };
    std::vector<std::vector<double>> rates(Count);
    // Runs of 10 steps for the run cycle: the same scenario, ended early.
    config::Scenario shortRun = sc;
    shortRun.simulation.tEndS = 10 * sc.cosim.exchangeStepS;
    shortRun.text = config::emitYaml(config::toYaml(shortRun));
    constexpr int kCycleRuns = 40;
    std::vector<double> cycleMs, directMs;
    for (int rep = 0; rep < repetitions && !services::stopRequested(); ++rep) {
        const std::string r = tag + "-" + std::to_string(rep);
        rates[Udp].push_back(udpPingPong(n));
        rates[DdsProc].push_back(ddsPingPong("bench-pp-" + r, n, true, stabnetExe));
        rates[DdsThread].push_back(ddsPingPong("bench-pt-" + r, n, false, stabnetExe));
        rates[Direct].push_back(directLockstep(sc));
        rates[LockEmbedded].push_back(fullLockstep(sc, "bench-le-" + r, false, stabnetExe));
        rates[LockProc].push_back(fullLockstep(sc, "bench-lp-" + r, true, stabnetExe));
        cycleMs.push_back(embeddedRunCycleMs(shortRun, "bench-rc-" + r, kCycleRuns));
        directMs.push_back(directRunMs(shortRun, kCycleRuns));
        std::printf("  repetition %d of %d: UDP %.0f, DDS %.0f / %.0f, lockstep in process %.0f, embedded %.0f, "
                    "process to process %.0f per second\n",
                    rep + 1, repetitions, rates[Udp].back(), rates[DdsProc].back(), rates[DdsThread].back(),
                    rates[Direct].back(), rates[LockEmbedded].back(), rates[LockProc].back());
    }
    if (rates[LockProc].empty()) return 1;  // stopped before the first repetition ended
    static const char* const names[Count] = {"UDP ping-pong", "DDS ping-pong process to process", "DDS ping-pong threads",
                                             "lockstep in process", "lockstep embedded", "lockstep process to process"};
    bool failed = false;
    for (int m = 0; m < Count; ++m)
        for (double v : rates[m])
            if (!(v > 0.0) || !std::isfinite(v)) {
                std::fprintf(stderr, "stabnet bench cosim: a %s measurement failed (no round trip completed)\n", names[m]);
                failed = true;
            }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        const std::size_t k = v.size() / 2;
        return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
    };
    const double udp = median(rates[Udp]);
    auto us = [](double rate) { return 1e6 / rate; };
    std::printf("\n%-56s %11s %11s %8s %19s\n", "measurement (median)", "per second", "round trip", "vs UDP",
                "range (per second)");
    auto row = [&](const char* what, int which) {
        const auto& v = rates[which];
        const double m = median(v);
        if (!(m > 0.0) || !(udp > 0.0)) {
            std::printf("%-56s %11s\n", what, "failed");
            return;
        }
        std::printf("%-56s %11.0f %8.1f us %7.2fx %9.0f-%-9.0f\n", what, m, us(m), us(m) / us(udp),
                    *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
    };
    row("raw UDP ping-pong, process to process (the floor)", Udp);
    row("DDS step topics ping-pong, process to process", DdsProc);
    row("DDS step topics ping-pong, threads in one process", DdsThread);
    row("lockstep with plant + CPSS, in-process (no DDS)", Direct);
    row("lockstep with plant + CPSS, embedded (DDS, threads)", LockEmbedded);
    row("lockstep with plant + CPSS, process to process (DDS)", LockProc);
    for (double v : cycleMs)
        if (!(v > 0.0)) failed = true;
    const double cycle = median(cycleMs), directRun = median(directMs);
    std::printf("\nrun cycle, %d runs of 10 steps in turn: embedded (DDS) %.2f ms per run (range %.2f-%.2f), in "
                "process %.3f ms per run; the cycle over DDS costs %.2f ms a run\n",
                kCycleRuns, cycle, *std::min_element(cycleMs.begin(), cycleMs.end()),
                *std::max_element(cycleMs.begin(), cycleMs.end()), directRun, cycle - directRun);
    // The co-simulation's throughput targets (docs/PERFORMANCE.md), on the
    // medians: the first ones (met since 2026-12-15 on a quiet machine) and
    // issue 17's, the embedded one as a ratio to the in-process lockstep of
    // the same run, so that a loaded machine does not decide it.
    const double proc = median(rates[LockProc]), embedded = median(rates[LockEmbedded]),
                 direct = median(rates[Direct]);
    auto verdict = [](bool met) { return met ? "met" : "NOT met"; };
    const bool ratioKnown = proc > 0.0 && udp > 0.0;
    const double procVsUdp = ratioKnown ? us(proc) / us(udp) : 0.0;
    const double embeddedVsDirect = direct > 0.0 ? embedded / direct : 0.0;
    std::printf("\ntargets (first): process to process >= 15000 steps/s: %s; its round trip <= 4x UDP: %s (%.2fx); "
                "embedded >= 50000 steps/s: %s\n",
                verdict(proc >= 15000.0), verdict(ratioKnown && procVsUdp <= 4.0), procVsUdp,
                verdict(embedded >= 50000.0));
    std::printf("targets (issue 17): embedded >= 0.6 of the in-process lockstep: %s (%.2f); embedded >= 100000 "
                "steps/s: %s (%.0f); process to process >= 25000 steps/s: %s (%.0f); its round trip <= 1.5x UDP: "
                "%s (%.2fx)\n",
                verdict(embeddedVsDirect >= 0.6), embeddedVsDirect, verdict(embedded >= 100000.0), embedded,
                verdict(proc >= 25000.0), proc, verdict(ratioKnown && procVsUdp <= 1.5), procVsUdp);
    return failed ? 1 : 0;
}

int benchEcho(const std::string& partition, int roundTrips) {
    ddsEcho(benchSettings(partition), roundTrips);
    return 0;
}

}  // namespace stabnet::app
