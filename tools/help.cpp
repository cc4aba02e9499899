// What `xylo --help` and `xylo CMD --help` show: each option's value as what it is (MM, N,
// X,Y,Z, FILE.json, m|mm) rather than CLI11's C++ type (TEXT, INT:INT>=0), and the exit codes.
#include "help.h"

#include <map>
#include <string>

namespace xylo::cli {

namespace {

/// The value of each option, by long name; "COMMAND/name" where a name means something else
/// in that command. An option not listed keeps a name made from its own (--foo-bar FOO_BAR).
const std::map<std::string, std::string>& metavars() {
    static const std::map<std::string, std::string> m = {
        {"output", "FILE"}, {"bake/output", "FILE.vdb"}, {"slice/output", "FILE.exr"}, {"fit/output", "FILE.toml"},
        {"plan/output", "FILE.json"}, {"merge/output", "FILE.vdb"}, {"convert/output", "FILE.nvdb"}, {"cut/output", "DIR"}, {"voxel", "MM"}, {"region", "X0,Y0,Z0,X1,Y1,Z1"},
        {"grids", "LIST"}, {"set", "KEY=VALUE"}, {"patch", "FILE.toml"}, {"species", "NAME"}, {"seed", "N"},
        {"threads", "N"}, {"units", "m|mm"}, {"up", "y|z"}, {"slice/up", "UX,UY,UZ"}, {"report", "FILE.json"},
        {"shard", "K/N|K"}, {"manifest", "FILE.json"},
        // slice
        {"png", "FILE.png"}, {"lic", "FILE.png"}, {"preset", "end|radial|tangential|rift"}, {"slice/height", "MM"},
        {"slice/azimuth", "DEG"}, {"distance", "MM"}, {"angle", "DEG"}, {"origin", "X,Y,Z"}, {"normal", "NX,NY,NZ"},
        {"size", "W,H"}, {"px", "N"}, {"spp", "N"}, {"channels", "LIST"}, {"light", "DEG|X,Y,Z"}, {"view", "X,Y,Z"},
        {"kd", "WEIGHT"}, {"ks", "WEIGHT"}, {"shininess", "EXPONENT"}, {"slice/model", "phong|marschner"}, {"eta", "INDEX"},
        {"fiber-weight", "WEIGHT"}, {"fiber-width", "DEG"}, {"sweep", "FROM,TO,STEPS"}, {"delay", "N"},
        {"lic-length", "PX"},
        // cut
        {"mesh", "FILE"}, {"mesh-units", "mm|cm|m|in"}, {"scale", "MM"}, {"rebuild-voxel", "MM"}, {"part", "NAME"},
        {"sawing", "flat|quarter|rift"}, {"pith-distance", "MM"}, {"cut/height", "MM"}, {"cut/azimuth", "DEG"},
        {"place", "X,Y,Z,RX,RY,RZ"}, {"cutlist", "FILE.toml"}, {"kerf", "MM"}, {"layout", "FILE.png|FILE.svg"},
        {"outputs", "LIST"}, {"texels-per-mm", "PER_MM"}, {"tet-size", "MM"}, {"tet-quality", "RATIO"},
        // fit
        {"image", "FILE"}, {"fit/model", "spiral|wavy|wavy+spiral|interlocked|auto"}, {"plot", "FILE.png|FILE.svg"},
        {"loss", "huber|cauchy|none"}, {"outlier-sigma", "SIGMA"}, {"ring-width", "MM"}, {"pixel-mm", "MM"},
        {"axis", "up|right|DEG"}, {"channel", "NAME"}, {"face", "tangential|rift|custom"}, {"smoothing-px", "PX"},
        {"band-px", "PX"}, {"save-profile", "FILE.csv"},
        // plan
        {"max-memory", "GB"}, {"shards", "N"}, {"bricks", "AxB"}, {"threads-per-shard", "N"}, {"shard-folder", "DIR"},
        {"slurm", "DIR"}, {"partition", "NAME"}, {"retries", "N"}, {"merge-output", "FILE.vdb"}, {"xylo", "PATH"},
        // sample, convert
        {"at", "X,Y,Z"}, {"sample/voxel", "MM"}, {"stats", "minmax|all"},
    };
    return m;
}

void tidy(CLI::App& cmd, const std::string& command) {
    for (CLI::Option* opt : cmd.get_options()) {
        if (opt->get_expected_max() == 0) continue;  // a flag
        if (opt->get_lnames().empty()) {
            if (opt->get_positional()) opt->type_name("");  // its name says it (CONFIG, SOURCE, FILE)
            continue;  // (a short name alone keeps CLI11's)
        }
        const std::string& name = opt->get_lnames()[0];
        std::string value;
        if (const auto it = metavars().find(command + "/" + name); it != metavars().end()) value = it->second;
        else if (const auto it2 = metavars().find(name); it2 != metavars().end()) value = it2->second;
        else
            for (const char c : name) value += c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        if (opt->get_expected_max() > 1) value += " ...";
        if (opt->get_required()) value += " (required)";
        opt->option_text(value);
    }
}

}  // namespace

void tidyHelp(CLI::App& app) {
    const std::string exits =
        "Exit codes: 0 done; 1 a runtime failure (a full disk, a file another process broke); 2 bad input or "
        "usage (the message names the file, line, key or option and what was expected); 130 interrupted "
        "(Ctrl-C, SIGTERM: nothing half-written is left).";
    app.footer(exits + "\nRun xylo COMMAND --help for a command's options; README.md and docs/ for the rest.");
    // verify's own: its exit code is its verdict.
    const std::string verifyExits =
        "Exit codes: 0 every file verified; 1 some unverifiable (no content hash: another tool wrote them) or a "
        "runtime failure; 2 any damaged or unreadable, a manifest's shard missing or another plan's, or bad usage.";
    for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
        tidy(*sub, sub->get_name());
        sub->footer(sub->get_name() == "verify" ? verifyExits : exits);
    }
}

}  // namespace xylo::cli
