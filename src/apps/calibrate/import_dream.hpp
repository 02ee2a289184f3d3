#pragma once
// `rigsense-calibrate import-dream ...`: argv without the program name and the subcommand.
int import_dream_main(int argc, char** argv);
