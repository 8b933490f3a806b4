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
extern const Command kCalibrate;
extern const Command kDiagnose;
extern const Command kMakeRecording;
// (add new commands here, one line each, and to kCommands in main.cpp)

}  // namespace ballast::cli
