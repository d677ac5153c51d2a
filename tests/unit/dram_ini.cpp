// The DRAMsim3 device-file reader: the shipped configs/dram/*.ini against
// hand-computed dram.* values, DRAMsim3's per-protocol burst and column rules,
// the unhonoured list (nothing dropped silently) and the InputErrors.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "DramConfig.h"
#include "Dramsim3Ini.h"
#include "geometry/Error.h"
#include "TestSupport.h"

using namespace grug;
namespace fs = std::filesystem;

namespace {

// The source tree: $GRUG_SOURCE_DIR, else the first parent of the working directory
// holding configs/README.md, else the tree this file was compiled from.
fs::path sourceDir()
{
    return grug::test::sourceDir();
}

Dramsim3Import shipped(const std::string& name)
{
    return importDramsim3Ini((sourceDir() / "configs" / "dram" / name).string());
}

std::map<std::string, std::string> valuesOf(const Dramsim3Import& im)
{
    std::map<std::string, std::string> m;
    for (const auto& [k, v] : im.values) EXPECT_TRUE(m.emplace(k, v).second) << "emitted twice: " << k;
    return m;
}

bool listed(const Dramsim3Import& im, const std::string& prefix)
{
    return std::any_of(im.unhonoured.begin(), im.unhonoured.end(),
                       [&](const std::string& u) { return u.rfind(prefix, 0) == 0; });
}

std::string joined(const std::vector<std::string>& v)
{
    std::string s;
    for (const std::string& x : v) s += x + "\n";
    return s;
}

// The clock period grugsim derives from the emitted dram.clock_mhz.
uint64_t periodPs(const std::map<std::string, std::string>& v)
{
    return dramPeriodPsFromMHz(std::stod(v.at("dram.clock_mhz")));
}

// The emitted values the current DramConfig knows, validated by it.
DramConfig asDramConfig(const std::map<std::string, std::string>& v)
{
    const auto u = [&](const char* k) { return uint32_t(std::stoul(v.at(k))); };
    DramConfig c;
    c.channels = u("dram.channels");
    c.banks = u("dram.banks");
    c.rowBytes = u("dram.row_bytes");
    c.burstBytes = u("dram.burst_bytes");
    c.clockMHz = std::stod(v.at("dram.clock_mhz"));
    c.tCl = u("dram.t_cl");
    c.tRcd = u("dram.t_rcd");
    c.tRp = u("dram.t_rp");
    c.tRas = u("dram.t_ras");
    c.tBurst = u("dram.t_burst");
    c.tRfc = u("dram.t_rfc");
    c.tRefi = u("dram.t_refi");
    c.refresh = v.at("dram.refresh") == "true";
    c.pagePolicy = v.at("dram.page_policy") == "\"open\"" ? DramPagePolicy::Open : DramPagePolicy::Closed;
    c.queueDepth = u("dram.queue_depth");
    return c;
}

// A small valid DDR4 file, one required key per line (line numbers in comments).
const std::string kMinimal = "[dram_structure]\n" // 1
                             "protocol = DDR4\n"  // 2
                             "bankgroups = 2\n"   // 3
                             "banks_per_group = 4\n"
                             "rows = 65536\n"
                             "columns = 1024\n"
                             "device_width = 16\n"
                             "BL = 8\n"      // 8
                             "[timing]\n"    // 9
                             "tCK = 0.833\n" // 10
                             "CL = 17\n"
                             "tRCD = 17\n" // 12
                             "tRP = 17\n"
                             "tRAS = 39\n"
                             "tRFC = 420\n"
                             "tREFI = 9360\n" // 16
                             "[system]\n"     // 17
                             "channels = 1\n"
                             "bus_width = 64\n"; // 19

std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

// The InputError message of importing `text` as dev.ini, "" when it imports.
std::string errorOf(const std::string& text)
{
    try {
        importDramsim3IniText(text, "dev.ini");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

Dramsim3Import imported(const std::string& text)
{
    return importDramsim3IniText(text, "dev.ini");
}

} // namespace

TEST(DramIni, ShippedDdr4MatchesHandComputedValues)
{
    const Dramsim3Import im = shipped("ddr4-2400-x16.ini");
    EXPECT_EQ(im.protocol, "DDR4");
    const auto v = valuesOf(im);
    EXPECT_EQ(v.at("dram.model"), "\"banked\"");
    EXPECT_EQ(v.at("dram.refresh"), "true");
    EXPECT_EQ(periodPs(v), 833u);
    EXPECT_EQ(v.at("dram.channels"), "2");
    EXPECT_EQ(v.at("dram.banks"), "8"); // 2 groups x 4
    EXPECT_EQ(v.at("dram.bank_groups"), "2");
    EXPECT_EQ(v.at("dram.rows"), "65536");
    EXPECT_EQ(v.at("dram.burst_bytes"), "64"); // 64 bits / 8 x BL8
    EXPECT_EQ(v.at("dram.row_bytes"), "8192"); // 1024 columns x 8 B (four x16 devices)
    EXPECT_EQ(v.at("dram.t_burst"), "4");      // DDR: BL/2
    const std::map<std::string, std::string> clocks = {
        {"dram.t_cl", "17"},   {"dram.t_rcd", "17"},    {"dram.t_rp", "17"},   {"dram.t_ras", "39"},
        {"dram.t_rfc", "420"}, {"dram.t_refi", "9360"}, {"dram.t_rrd_s", "7"}, {"dram.t_rrd_l", "8"},
        {"dram.t_ccd_s", "4"}, {"dram.t_ccd_l", "6"},   {"dram.t_faw", "36"},  {"dram.t_rtp", "9"}};
    for (const auto& [k, want] : clocks) EXPECT_EQ(v.at(k), want) << k;
    EXPECT_EQ(v.at("dram.page_policy"), "\"open\"");
    EXPECT_EQ(v.at("dram.queue_depth"), "32");
    EXPECT_EQ(v.at("dram.address_mapping"), "\"rorabgbachco\"");
    EXPECT_EQ(im.power.at("VDD"), 1.2);
    EXPECT_EQ(im.power.at("IDD0"), 60.0);
    EXPECT_EQ(im.power.size(), 12u);
    // The energy model's currents become dram.power.*; the rest of [power] stays listed.
    EXPECT_EQ(v.at("dram.power.idd4r"), "170");
    EXPECT_EQ(v.at("dram.power.vdd"), "1.2");
    EXPECT_EQ(v.at("dram.power.devices"), "4"); // 64-bit bus of x16 devices
    EXPECT_FALSE(listed(im, "[power] IDD4R"));
    for (const char* k :
         {"[timing] CWL = 12 (", "[timing] tWR = 18 (", "[timing] tRFC2 = 312 (", "[power] IDD2P = 25 (",
          "[power] VPP = 2.5 (", "[system] queue_structure = PER_BANK (", "[other] epoch_period = 100000 ("})
        EXPECT_TRUE(listed(im, k)) << k << "\n" << joined(im.unhonoured);
    EXPECT_FALSE(listed(im, "[timing] AL")) << "AL = 0 is what the model does";
    EXPECT_FALSE(listed(im, "[system] channel_size")) << "one rank";
    EXPECT_FALSE(listed(im, "[system] refresh_policy"));
    EXPECT_NO_THROW(asDramConfig(v).validate());
}

TEST(DramIni, ShippedGddr5MatchesHandComputedValues)
{
    const Dramsim3Import im = shipped("gddr5.ini");
    EXPECT_EQ(im.protocol, "GDDR5");
    const auto v = valuesOf(im);
    EXPECT_EQ(periodPs(v), 500u);
    EXPECT_EQ(v.at("dram.clock_mhz"), "2000");
    EXPECT_EQ(v.at("dram.channels"), "8");
    EXPECT_EQ(v.at("dram.banks"), "16");
    EXPECT_EQ(v.at("dram.bank_groups"), "4");
    EXPECT_EQ(v.at("dram.rows"), "16384");
    EXPECT_EQ(v.at("dram.burst_bytes"), "32"); // 32 bits / 8 x BL8
    EXPECT_EQ(v.at("dram.row_bytes"), "4096"); // 128 bursts x 8 beats x 4 B
    EXPECT_EQ(v.at("dram.t_burst"), "2");      // GDDR5: BL/4
    EXPECT_EQ(v.at("dram.t_cl"), "24");
    EXPECT_EQ(v.at("dram.t_rcd"), "24"); // from tRCDRD
    EXPECT_EQ(v.at("dram.t_rp"), "24");
    EXPECT_EQ(v.at("dram.t_ras"), "56");
    EXPECT_EQ(v.at("dram.t_rfc"), "220");
    EXPECT_EQ(v.at("dram.t_refi"), "3906");
    EXPECT_EQ(v.at("dram.t_ccd_s"), "2");
    EXPECT_EQ(v.at("dram.t_ccd_l"), "3");
    EXPECT_EQ(v.at("dram.t_faw"), "46");
    EXPECT_EQ(v.at("dram.address_mapping"), "\"rorababgchco\"");
    EXPECT_EQ(im.power.at("VDD"), 1.5);
    EXPECT_TRUE(listed(im, "[timing] tRCDWR = 20 (")) << joined(im.unhonoured);
    EXPECT_TRUE(listed(im, "[timing] t32AW = 368 (")) << joined(im.unhonoured);
    EXPECT_NO_THROW(asDramConfig(v).validate());
}

// Every key of a shipped file is translated or listed: none is dropped silently.
TEST(DramIni, ShippedFilesDropNothing)
{
    const std::set<std::string> translated = {"protocol",
                                              "bankgroups",
                                              "banks_per_group",
                                              "bankgroup_enable",
                                              "rows",
                                              "columns",
                                              "device_width",
                                              "BL",
                                              "tCK",
                                              "AL",
                                              "CL",
                                              "tRCD",
                                              "tRCDRD",
                                              "tRP",
                                              "tRAS",
                                              "tRFC",
                                              "tREFI",
                                              "tRRD_S",
                                              "tRRD_L",
                                              "tCCD_S",
                                              "tCCD_L",
                                              "tFAW",
                                              "tRTP",
                                              "channels",
                                              "bus_width",
                                              "channel_size",
                                              "address_mapping",
                                              "row_buf_policy",
                                              "trans_queue_size",
                                              "refresh_policy",
                                              "VDD",
                                              "IDD0",
                                              "IDD2N",
                                              "IDD3N",
                                              "IDD4R",
                                              "IDD4W",
                                              "IDD5AB"};
    for (const char* name : {"ddr4-2400-x16.ini", "gddr5.ini"}) {
        const Dramsim3Import im = shipped(name);
        std::ifstream in(sourceDir() / "configs" / "dram" / name);
        std::string line, section;
        int keys = 0;
        while (std::getline(in, line)) {
            line = line.substr(0, line.find_first_of(";#"));
            const size_t b = line.find_first_not_of(" \t");
            if (b == std::string::npos) continue;
            if (line[b] == '[') {
                section = line.substr(b, line.find(']') - b + 1);
                continue;
            }
            const std::string key = line.substr(b, line.find_first_of(" \t=", b) - b);
            ++keys;
            if (!translated.count(key) || section == "[other]") {
                EXPECT_TRUE(listed(im, section + " " + key + " = ")) << name << ": " << section << " " << key;
            }
        }
        EXPECT_GT(keys, 40) << name;
    }
}

TEST(DramIni, ValuesComeInTheContractOrder)
{
    const std::vector<std::string> order = {
        "dram.model",       "dram.refresh",      "dram.clock_mhz",    "dram.channels",    "dram.banks",
        "dram.bank_groups", "dram.rows",         "dram.burst_bytes",  "dram.row_bytes",   "dram.t_burst",
        "dram.t_cl",        "dram.t_rcd",        "dram.t_rp",         "dram.t_ras",       "dram.t_rfc",
        "dram.t_refi",      "dram.t_rrd_s",      "dram.t_rrd_l",      "dram.t_ccd_s",     "dram.t_ccd_l",
        "dram.t_faw",       "dram.t_rtp",        "dram.page_policy",  "dram.queue_depth", "dram.address_mapping",
        "dram.power.vdd",   "dram.power.idd0",   "dram.power.idd2n",  "dram.power.idd3n", "dram.power.idd4r",
        "dram.power.idd4w", "dram.power.idd5ab", "dram.power.devices"};
    const Dramsim3Import im = shipped("ddr4-2400-x16.ini");
    ASSERT_EQ(im.values.size(), order.size());
    for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(im.values[i].first, order[i]) << i;
}

TEST(DramIni, OptionalKeysTakeTheirDefaults)
{
    const auto v = valuesOf(imported(kMinimal));
    for (const char* k : {"dram.t_rrd_s", "dram.t_rrd_l", "dram.t_ccd_s", "dram.t_ccd_l", "dram.t_faw", "dram.t_rtp"})
        EXPECT_EQ(v.count(k), 0u) << k << " is emitted only when the file has it";
    EXPECT_EQ(v.at("dram.page_policy"), "\"open\"");
    EXPECT_EQ(v.at("dram.queue_depth"), "32");
    EXPECT_EQ(v.at("dram.address_mapping"), "\"chrobabgraco\"");
    EXPECT_TRUE(imported(kMinimal).unhonoured.empty()) << joined(imported(kMinimal).unhonoured);

    const std::string sys =
        kMinimal + "row_buf_policy = CLOSE_PAGE\ntrans_queue_size = 12\naddress_mapping = RoRaBgBaChCo\n";
    const auto w = valuesOf(imported(sys));
    EXPECT_EQ(w.at("dram.page_policy"), "\"closed\"");
    EXPECT_EQ(w.at("dram.queue_depth"), "12");
    EXPECT_EQ(w.at("dram.address_mapping"), "\"rorabgbachco\"");
}

// DRAMsim3's burst_cycle (configuration.cc): GDDR5 BL/4, GDDR5X BL/8, GDDR6 BL/16,
// all others BL/2; GDDR columns count bursts (x BL), HBM columns two beats (x 2).
TEST(DramIni, BurstClocksAndColumnsFollowDramsim3PerProtocol)
{
    struct Case {
        const char* protocol;
        int bl, columns, width, tBurst, rowBytes;
    };
    const Case cases[] = {{"DDR3", 8, 1024, 64, 4, 8192},    {"DDR4", 8, 1024, 64, 4, 8192},
                          {"LPDDR4", 16, 1024, 32, 8, 4096}, {"GDDR5", 8, 128, 32, 2, 4096},
                          {"GDDR5X", 16, 64, 32, 2, 4096},   {"GDDR6", 16, 64, 16, 1, 2048},
                          {"HBM", 4, 64, 128, 2, 2048},      {"HBM2", 4, 64, 128, 2, 2048}};
    for (const Case& c : cases) {
        std::string t = replaced(kMinimal, "protocol = DDR4", std::string("protocol = ") + c.protocol);
        t = replaced(t, "BL = 8", "BL = " + std::to_string(c.bl));
        t = replaced(t, "columns = 1024", "columns = " + std::to_string(c.columns));
        t = replaced(t, "device_width = 16", "device_width = " + std::to_string(c.width));
        t = replaced(t, "bus_width = 64", "bus_width = " + std::to_string(c.width));
        const auto v = valuesOf(imported(t));
        EXPECT_EQ(v.at("dram.t_burst"), std::to_string(c.tBurst)) << c.protocol;
        EXPECT_EQ(v.at("dram.row_bytes"), std::to_string(c.rowBytes)) << c.protocol;
        EXPECT_EQ(v.at("dram.burst_bytes"), std::to_string(c.width / 8 * c.bl)) << c.protocol;
        EXPECT_EQ(dramsim3BurstClocks(c.protocol, uint32_t(c.bl)), uint32_t(c.tBurst)) << c.protocol;
    }
    EXPECT_NE(
        errorOf(replaced(kMinimal, "protocol = DDR4", "protocol = GDDR6")).find("dev.ini:8: [dram_structure] BL:"),
        std::string::npos); // BL8 is half a GDDR6 clock in DRAMsim3's rule
}

TEST(DramIni, GddrTimesActToReadWithTrcdrd)
{
    std::string t = replaced(kMinimal, "protocol = DDR4", "protocol = GDDR5");
    t = replaced(t, "tRCD = 17\n", "tRCD = 17\ntRCDRD = 21\n");
    const Dramsim3Import im = imported(t);
    EXPECT_EQ(valuesOf(im).at("dram.t_rcd"), "21");
    EXPECT_TRUE(listed(im, "[timing] tRCD = 17 (")) << joined(im.unhonoured);
    // Without tRCDRD, tRCD stands in; on DDR4, tRCDRD is DRAMsim3's GDDR-only key.
    EXPECT_EQ(valuesOf(imported(replaced(kMinimal, "protocol = DDR4", "protocol = GDDR5"))).at("dram.t_rcd"), "17");
    const Dramsim3Import ddr = imported(replaced(kMinimal, "tRCD = 17\n", "tRCD = 17\ntRCDRD = 21\n"));
    EXPECT_EQ(valuesOf(ddr).at("dram.t_rcd"), "17");
    EXPECT_TRUE(listed(ddr, "[timing] tRCDRD = 21 (")) << joined(ddr.unhonoured);
}

// dram.clock_mhz carries enough digits that grugsim's period rounding gives tCK to the ps.
TEST(DramIni, ClockRoundTripsToTheDevicePeriod)
{
    for (const char* tck :
         {"0.357", "0.5", "0.625", "0.667", "0.682", "0.75", "0.833", "0.937", "1.071", "1.25", "2.5"}) {
        const auto v = valuesOf(imported(replaced(kMinimal, "tCK = 0.833", std::string("tCK = ") + tck)));
        EXPECT_EQ(std::stod(v.at("dram.clock_mhz")), 1000.0 / std::stod(tck)) << tck << ": " << v.at("dram.clock_mhz");
        EXPECT_EQ(periodPs(v), uint64_t(std::llround(std::stod(tck) * 1000))) << tck;
    }
}

TEST(DramIni, BankgroupEnableFalseFoldsTheGroups)
{
    const auto v = valuesOf(imported(replaced(kMinimal, "BL = 8\n", "BL = 8\nbankgroup_enable = false\n")));
    EXPECT_EQ(v.at("dram.banks"), "8");
    EXPECT_EQ(v.at("dram.bank_groups"), "1");
}

TEST(DramIni, UnhonouredSettingsAreListed)
{
    const std::string t =
        replaced(kMinimal, "tRCD = 17\n", "tRCD = 17\ntWR = 18\nAL = 2\nfoo_bar = 3\n") +
        "channel_size = 8192\nrefresh_policy = BANK_LEVEL_STAGGERED\ncmd_queue_size = 8\n"
        "[power]\nVDD = 1.2\nIDD0 = 60\nIDD6x = 30\n[other]\noutput_level = 1\n[thermal]\namb_temp = 40\n";
    const Dramsim3Import im = imported(t);
    const std::string all = joined(im.unhonoured);
    EXPECT_TRUE(listed(im, "[timing] tWR = 18 (writes are not modelled)")) << all;
    EXPECT_TRUE(listed(im, "[timing] AL = 2 (")) << all;
    EXPECT_TRUE(listed(im, "[timing] foo_bar = 3 (not a DRAMsim3 setting")) << all;
    // 8 Gb x16, four devices: 4096 MB a rank.
    EXPECT_TRUE(listed(im, "[system] channel_size = 8192 (2 ranks of 4096 MB; the model has one rank per channel)"))
        << all;
    EXPECT_TRUE(listed(im, "[system] refresh_policy = BANK_LEVEL_STAGGERED (")) << all;
    EXPECT_TRUE(listed(im, "[system] cmd_queue_size = 8 (")) << all;
    EXPECT_FALSE(listed(im, "[power] VDD")) << all; // read: dram.power.vdd
    EXPECT_FALSE(listed(im, "[power] IDD0")) << all;
    EXPECT_TRUE(listed(im, "[power] IDD6x = 30 (power-down and self-refresh currents are not in the energy model)"))
        << all;
    EXPECT_TRUE(listed(im, "[other] output_level = 1 (")) << all;
    EXPECT_TRUE(listed(im, "[thermal] amb_temp = 40 (")) << all;
    EXPECT_EQ(im.unhonoured.size(), 9u) << all;
    EXPECT_EQ(im.power.at("IDD0"), 60.0);
    EXPECT_EQ(im.power.at("VDD"), 1.2);
}

TEST(DramIni, RanksFromChannelSize)
{
    // channel_size absent: DRAMsim3's 1024 MB default, here a quarter of a rank: one rank.
    EXPECT_TRUE(imported(kMinimal).unhonoured.empty());
    // Rows / 16 make a 256 MB rank: the default 1024 MB holds four.
    const Dramsim3Import small = imported(replaced(kMinimal, "rows = 65536", "rows = 4096"));
    ASSERT_EQ(small.unhonoured.size(), 1u);
    EXPECT_NE(small.unhonoured[0].find("channel_size absent"), std::string::npos) << small.unhonoured[0];
    EXPECT_NE(small.unhonoured[0].find("4 ranks of 256 MB"), std::string::npos) << small.unhonoured[0];
    EXPECT_TRUE(imported(kMinimal + "channel_size = 4096\n").unhonoured.empty());
    EXPECT_TRUE(
        listed(imported(kMinimal + "channel_size = 2048\n"), "[system] channel_size = 2048 (less than one rank"));
    EXPECT_TRUE(listed(imported(kMinimal + "channel_size = 6144\n"),
                       "[system] channel_size = 6144 (DRAMsim3 rounds it down to 4096 MB)"));
}

TEST(DramIni, SyntaxCommentsCaseAndWhitespace)
{
    const std::string t = "; a device\n\n  [Dram_Structure]  # trailing\n"
                          "protocol=DDR4 ; trailing\n bankgroups\t=\t2\nBANKS_PER_GROUP = 4#x\nrows = 65536\n"
                          "columns = 1024\ndevice_width = 16\nbl = 8\r\n"
                          "[timing]\ntck = 0.833\ncl = 17\ntrcd = 17\ntrp = 17\ntras = 39\ntrfc = 420\ntrefi = 9360\n"
                          "[system]\nchannels = 1\nbus_width = 64\n";
    const Dramsim3Import im = imported(t);
    EXPECT_EQ(im.protocol, "DDR4");
    EXPECT_EQ(valuesOf(im).at("dram.banks"), "8");
    EXPECT_TRUE(im.unhonoured.empty()) << joined(im.unhonoured);
}

TEST(DramIni, MissingRequiredKeysNameFileAndKey)
{
    const std::vector<std::pair<std::string, std::string>> lines = {{"protocol = DDR4\n", "protocol"},
                                                                    {"bankgroups = 2\n", "bankgroups"},
                                                                    {"banks_per_group = 4\n", "banks_per_group"},
                                                                    {"rows = 65536\n", "rows"},
                                                                    {"columns = 1024\n", "columns"},
                                                                    {"device_width = 16\n", "device_width"},
                                                                    {"BL = 8\n", "BL"},
                                                                    {"tCK = 0.833\n", "tCK"},
                                                                    {"CL = 17\n", "CL"},
                                                                    {"tRCD = 17\n", "tRCD"},
                                                                    {"tRP = 17\n", "tRP"},
                                                                    {"tRAS = 39\n", "tRAS"},
                                                                    {"tRFC = 420\n", "tRFC"},
                                                                    {"tREFI = 9360\n", "tREFI"},
                                                                    {"channels = 1\n", "channels"},
                                                                    {"bus_width = 64\n", "bus_width"}};
    EXPECT_EQ(errorOf(kMinimal), "");
    for (const auto& [line, key] : lines) {
        const std::string m = errorOf(replaced(kMinimal, line, ""));
        EXPECT_EQ(m.rfind("dev.ini: [", 0), 0u) << m;
        EXPECT_NE(m.find("] " + key + ": required key missing"), std::string::npos) << key << ": " << m;
    }
    EXPECT_EQ(errorOf(replaced(replaced(kMinimal, "protocol = DDR4", "protocol = GDDR5"), "tRCD = 17\n", "")),
              "dev.ini: [timing] tRCDRD: required key missing (GDDR5 times ACT -> READ with tRCDRD)");
}

TEST(DramIni, BadValuesNameFileLineAndKey)
{
    EXPECT_EQ(errorOf(replaced(kMinimal, "tCK = 0.833", "tCK = abc")),
              "dev.ini:10: [timing] tCK: not a number (got 'abc')");
    EXPECT_EQ(errorOf(replaced(kMinimal, "tRCD = 17", "tRCD = 17.5")),
              "dev.ini:12: [timing] tRCD: must be a whole number from 0 to 4294967295 (got '17.5')");
    EXPECT_EQ(errorOf(replaced(kMinimal, "tRCD = 17", "tRCD = -1")),
              "dev.ini:12: [timing] tRCD: must be a whole number from 0 to 4294967295 (got '-1')");
    EXPECT_EQ(errorOf(replaced(kMinimal, "tCK = 0.833", "tCK = 0")),
              "dev.ini:10: [timing] tCK: must be a positive period in ns (got '0')");
    EXPECT_NE(errorOf(replaced(kMinimal, "rows = 65536", "rows = 60000"))
                  .find("dev.ini:5: [dram_structure] rows: must be a power of two"),
              std::string::npos);
    EXPECT_NE(errorOf(replaced(kMinimal, "bus_width = 64", "bus_width = 8")).find("dev.ini:19: [system] bus_width: "),
              std::string::npos);
    EXPECT_EQ(errorOf(kMinimal + "[power]\nIDD0 = lots\n"), "dev.ini:21: [power] IDD0: not a number (got 'lots')");
    EXPECT_EQ(errorOf(replaced(kMinimal, "BL = 8\n", "BL = 8\nbankgroup_enable = maybe\n")),
              "dev.ini:9: [dram_structure] bankgroup_enable: must be true or false (got 'maybe')");
}

TEST(DramIni, DuplicateKeysAndMalformedLines)
{
    EXPECT_EQ(errorOf(kMinimal + "[timing]\ntrcd = 18\n"),
              "dev.ini:21: [timing] trcd: duplicate key (first set on line 12)");
    EXPECT_EQ(errorOf("tCK = 1\n" + kMinimal), "dev.ini:1: 'tCK = 1' comes before the first [section]");
    EXPECT_EQ(errorOf(kMinimal + "just words\n"), "dev.ini:20: [system]: expected 'key = value' (got 'just words')");
    EXPECT_EQ(errorOf(kMinimal + "[system\n"), "dev.ini:20: expected '[section]' (got '[system')");
}

TEST(DramIni, BadMappingPolicyAndProtocolNameTheValue)
{
    for (const char* m : {"chrobabgra", "chrobabgraro", "chrobabgraxx", "chrobabgracoch"}) {
        const std::string e = errorOf(kMinimal + "address_mapping = " + m + "\n");
        EXPECT_EQ(e.rfind("dev.ini:20: [system] address_mapping: must be six distinct", 0), 0u) << e;
        EXPECT_NE(e.find(std::string("(got '") + m + "')"), std::string::npos) << e;
    }
    EXPECT_EQ(errorOf(kMinimal + "row_buf_policy = OPEN\n"),
              "dev.ini:20: [system] row_buf_policy: must be OPEN_PAGE or CLOSE_PAGE (got 'OPEN')");
    EXPECT_EQ(
        errorOf(kMinimal + "refresh_policy = SOMETIMES\n").rfind("dev.ini:20: [system] refresh_policy: must be", 0),
        0u);
    for (const char* p : {"DDR5", "HMC", "ddr4"}) {
        const std::string e = errorOf(replaced(kMinimal, "protocol = DDR4", std::string("protocol = ") + p));
        EXPECT_EQ(e.rfind(std::string("dev.ini:2: [dram_structure] protocol: unknown protocol '") + p + "'", 0), 0u)
            << e;
    }
}

TEST(DramIni, UnreadableFileNamesThePath)
{
    try {
        importDramsim3Ini("/nonexistent/dev.ini");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "/nonexistent/dev.ini: cannot open the DRAMsim3 device file");
    }
    // A device or a folder is refused before reading: /dev/zero would never end.
    for (const char* path : {"/dev/zero", "/tmp"}) {
        try {
            importDramsim3Ini(path);
            FAIL() << path << ": no error";
        } catch (const InputError& e) {
            EXPECT_EQ(std::string(e.what()),
                      std::string(path) + ": not a regular file (a DRAMsim3 device file is expected)");
        }
    }
}
