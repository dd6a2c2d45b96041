// Light and dark themes for the Fusion style, chosen in View > Theme and kept between runs.
#pragma once

namespace perch::ui {

enum class Theme { kLight, kDark };

// Sets the application's palette (call after QApplication exists).
void ApplyTheme(Theme theme);
Theme SavedTheme();  // light unless the analyst chose dark
void SaveTheme(Theme theme);

}  // namespace perch::ui
