#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "headless/headless_script.h"

namespace grasp::cli {

CommandFamily addHeadlessCommand(CLI::App& app) {
    struct Options {
        std::string script, out_dir = "out";
    };
    auto o = std::make_shared<Options>();
    auto* headless = app.add_subcommand("headless",
                                        "run a scripted studio session on EGL (no display) and write its screenshots");
    headless->add_option("--script", o->script, "the JSON script (docs/headless-script.md)")
        ->required()
        ->check(CLI::ExistingFile);
    headless->add_option("--out", o->out_dir, "folder for the screenshots (default: out)");
    return {[=] { return headless->parsed(); },
            [=] {
                const auto result = studio::runHeadlessScript(o->script, o->out_dir);
                for (const auto& path : result.screenshots) std::printf("%s\n", path.string().c_str());
                if (result.failed_actions > 0)
                    std::fprintf(stderr, "headless: %d actions failed and went to the studio's log (keep_going)\n",
                                 result.failed_actions);
                return 0;
            }};
}

}  // namespace grasp::cli
