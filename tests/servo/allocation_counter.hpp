#pragma once
// Counts every allocation of the test executable (global operator new is replaced in
// allocation_counter.cpp, its own translation unit so that no caller inlines it).
namespace vine::servo::testing {
long allocationCount();
}  // namespace vine::servo::testing
