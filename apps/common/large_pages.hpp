#pragma once
// The apps' memory set-up (large_pages.cpp): a header of its own, so that large_pages.cpp does not
// compile CLI11 with app_main.hpp (6 s of a Release build, 12 s of the sanitizer tree's, for
// aer-view's copy of it).

namespace aer::app {

// Starts the program again (same argv, same process) with glibc's heap in transparent huge pages
// where the kernel's THP mode is "madvise" and the user has not set glibc.malloc.hugetlb; returns
// where it does not (large_pages.cpp says why). Call first thing in main.
void preferHugePages(char** argv);

}  // namespace aer::app
