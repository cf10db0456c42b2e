// The secure mode's directory check (services/dds/security.h): before any
// participant is made, a directory that lacks a file is refused with every
// missing file named and what it is for; a complete one sets the three
// plugins' properties with file:// URIs (what Fast DDS 2.9's PKI-DH accepts).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <fstream>
#include <string>

#include "services/dds/participant.h"
#include "services/dds/security.h"

using stabnet::services::dds::applySecurity;
using stabnet::services::dds::DdsError;
using stabnet::services::dds::securityFileNames;

namespace {
std::string errorOf(const std::string& dir) {
    eprosima::fastdds::dds::DomainParticipantQos q;
    try {
        applySecurity(dir, q);
    } catch (const DdsError& e) {
        return e.what();
    }
    return "";
}
std::filesystem::path freshDir(const std::string& tag) {
    const auto d = std::filesystem::temp_directory_path() / ("stabnet_sec_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}
}  // namespace

TEST(SecurityFiles, ANonexistentDirectoryIsRefused) {
    const std::string msg = errorOf("/nonexistent/stabnet-identity");
    EXPECT_NE(msg.find("--security /nonexistent/stabnet-identity: not a directory"), std::string::npos) << msg;
}

TEST(SecurityFiles, EveryMissingFileIsNamedWithWhatItIsFor) {
    const auto d = freshDir("missing");
    std::ofstream(d / "cert.pem") << "x";
    std::ofstream(d / "identity_ca.pem") << "x";
    const std::string msg = errorOf(d.string());
    for (const char* f : {"permissions_ca.pem", "governance.p7s", "permissions.p7s", "key.pem"})
        EXPECT_NE(msg.find((d / f).string() + ": missing ("), std::string::npos) << f << ": " << msg;
    EXPECT_EQ(msg.find((d / "cert.pem").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("the signed permissions of this identity"), std::string::npos) << msg;
    EXPECT_NE(msg.find("scripts/make-security.sh"), std::string::npos) << msg;
    std::filesystem::remove_all(d);
}

TEST(SecurityFiles, ACompleteDirectorySetsThePluginsWithFileUris) {
    const auto d = freshDir("complete");
    for (const auto& f : securityFileNames()) std::ofstream(d / f) << "x";
    eprosima::fastdds::dds::DomainParticipantQos q;
    ASSERT_NO_THROW(applySecurity(d.string(), q));
    const auto value = [&](const std::string& name) {
        const std::string* v = eprosima::fastrtps::rtps::PropertyPolicyHelper::find_property(q.properties(), name);
        return v ? *v : std::string("(unset)");
    };
    EXPECT_EQ(value("dds.sec.auth.plugin"), "builtin.PKI-DH");
    EXPECT_EQ(value("dds.sec.access.plugin"), "builtin.Access-Permissions");
    EXPECT_EQ(value("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
    EXPECT_EQ(value("dds.sec.auth.builtin.PKI-DH.private_key"), "file://" + (d / "key.pem").string());
    EXPECT_EQ(value("dds.sec.access.builtin.Access-Permissions.governance"), "file://" + (d / "governance.p7s").string());
    std::filesystem::remove_all(d);
}

TEST(SecurityFiles, TheEmbeddedModeRefusesASecurityDirectoryNamingTheOption) {
    EXPECT_NO_THROW(stabnet::services::dds::refuseSecurityInProcess("", "every service"));
    try {
        stabnet::services::dds::refuseSecurityInProcess("/etc/stabnet/orch", "every service");
        FAIL() << "a security directory was accepted for the embedded mode";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("--security /etc/stabnet/orch: --mode embedded runs every service"),
                  std::string::npos)
            << e.what();
    }
}

// A stalled DDS Security handshake (services/dds/discovery_log.h): of the two
// participants, the one of the smaller GUID prefix gives up first and joins
// again; the other only much later, so that both do not come back at once.
TEST(HandshakeGiveUp, TheSmallerSideGivesUpFirstTheOtherOnlyMuchLater) {
    using stabnet::services::dds::givesUpOnHandshake;
    using std::chrono::milliseconds;
    const std::string small = "01.0f.25.3c.00.00.00.00.01.00.00.00", large = "01.0f.25.3c.00.00.00.00.02.00.00.00";
    EXPECT_FALSE(givesUpOnHandshake(small, large, milliseconds(4900)));  // a slow handshake is not a stall
    EXPECT_TRUE(givesUpOnHandshake(small, large, milliseconds(5000)));
    EXPECT_FALSE(givesUpOnHandshake(large, small, milliseconds(5000)));
    EXPECT_FALSE(givesUpOnHandshake(large, small, milliseconds(11900)));
    EXPECT_TRUE(givesUpOnHandshake(large, small, milliseconds(12000)));  // its peer did not start again
    // The octets are fixed-width hex, so the text order is the numbers' order.
    EXPECT_TRUE(givesUpOnHandshake("01.0f.25.3c.00.00.00.00.0a.00.00.00", "01.0f.25.3c.00.00.00.00.10.00.00.00",
                                   milliseconds(5000)));
}
