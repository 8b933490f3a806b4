// The subcommands of `ballast`, one file each in commands/. main.cpp's table lists them.
#pragma once
#include "cli.h"

namespace ballast::cli {

extern const Command kInfo;
extern const Command kExport;
extern const Command kMakeScans;
extern const Command kConvert;
extern const Command kGenerate;
extern const Command kStats;
extern const Command kCompare;
extern const Command kSimulate;
extern const Command kCrushTest;
extern const Command kHummel;
extern const Command kReportIndex;
extern const Command kConfigKeys;
// (add new commands here, one line each, and to kCommands in main.cpp)

}  // namespace ballast::cli
