//! File dialogs drawn with egui: Open (Ctrl+O), Save preset (Ctrl+S) and Save screenshot as (Ctrl+Shift+S).
//! They need no system libraries, so they work on a bare X server as on a desktop. The folder listing and
//! the choice are plain state (`FileDialog`), tested without a window; `show` draws them.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

/// What a dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    Open,
    SavePreset,
    SaveScreenshot,
}

impl Purpose {
    pub fn title(self) -> &'static str {
        match self {
            Purpose::Open => "Open",
            Purpose::SavePreset => "Save preset",
            Purpose::SaveScreenshot => "Save screenshot as",
        }
    }

    /// The file kinds listed (and, when saving, the one a name without extension gets).
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Purpose::Open => &["gltf", "glb", "toml", "png", "hdr", "exr"],
            Purpose::SavePreset => &["toml"],
            Purpose::SaveScreenshot => &["png"],
        }
    }

    pub fn saves(self) -> bool {
        self != Purpose::Open
    }

    fn button(self) -> &'static str {
        if self.saves() {
            "Save"
        } else {
            "Open"
        }
    }
}

/// One row of the listing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    pub name: String,
    pub is_dir: bool,
}

/// What the dialog did this frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    StillOpen,
    Cancelled,
    Chosen(PathBuf),
}

/// A file dialog's state: the folder shown, its listing, the name typed or picked.
#[derive(Clone, Debug)]
pub struct FileDialog {
    pub purpose: Purpose,
    pub dir: PathBuf,
    /// The name field: a file in `dir`, or a path (absolute, or relative to `dir`).
    pub name: String,
    pub entries: Vec<Entry>,
    /// Why the folder could not be listed or the choice was refused.
    pub error: Option<String>,
    pub recent: Vec<PathBuf>,
    dir_text: String,
    focus_name: bool,
}

impl FileDialog {
    pub fn new(purpose: Purpose, dir: &Path, name: &str, recent: Vec<PathBuf>) -> Self {
        let dir = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
        let mut d = Self { purpose, dir_text: dir.display().to_string(), dir, name: name.into(), entries: Vec::new(), error: None, recent, focus_name: true };
        d.list();
        d
    }

    /// Lists the folder: sub-folders first, then the files of the kinds this dialog takes, each sorted by
    /// name; hidden entries are left out.
    pub fn list(&mut self) {
        self.entries.clear();
        self.dir_text = self.dir.display().to_string();
        let read = match std::fs::read_dir(&self.dir) {
            Ok(read) => read,
            Err(e) => {
                self.error = Some(format!("{}: {e}", self.dir.display()));
                return;
            }
        };
        self.error = None;
        let extensions = self.purpose.extensions();
        for entry in read.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if name.starts_with('.') {
                continue;
            }
            let is_dir = entry.path().is_dir();
            let wanted = is_dir || Path::new(&name).extension().and_then(|e| e.to_str()).is_some_and(|e| extensions.contains(&e.to_ascii_lowercase().as_str()));
            if wanted {
                self.entries.push(Entry { name, is_dir });
            }
        }
        self.entries.sort_by(|a, b| b.is_dir.cmp(&a.is_dir).then_with(|| a.name.to_lowercase().cmp(&b.name.to_lowercase())));
    }

    /// Shows a sub-folder.
    pub fn enter(&mut self, name: &str) {
        self.go_to(&self.dir.join(name));
    }

    /// Shows the parent folder.
    pub fn up(&mut self) {
        if let Some(parent) = self.dir.parent().map(Path::to_path_buf) {
            self.go_to(&parent);
        }
    }

    /// Shows a folder given by its path; a path that is not a folder is refused and the listing kept.
    pub fn go_to(&mut self, path: &Path) {
        if path.is_dir() {
            self.dir = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
            self.list();
        } else {
            self.error = Some(format!("{}: not a folder", path.display()));
            self.dir_text = self.dir.display().to_string();
        }
    }

    /// The file the name field names. Opening: it must be a file. Saving: it must have a name, gets the
    /// dialog's extension when it has none, and its folder must exist.
    pub fn choose(&self) -> Result<PathBuf> {
        let name = self.name.trim();
        if name.is_empty() {
            bail!("type a file name, or pick a file");
        }
        let mut path = self.dir.join(name);
        if self.purpose.saves() {
            if path.extension().is_none() {
                path.set_extension(self.purpose.extensions()[0]);
            }
            let parent = path.parent().unwrap_or(Path::new("."));
            if !parent.is_dir() {
                bail!("{}: no such folder", parent.display());
            }
            if path.is_dir() {
                bail!("{}: is a folder", path.display());
            }
        } else if path.is_dir() {
            bail!("{}: is a folder; double-click it to look inside", path.display());
        } else if !path.is_file() {
            bail!("{}: no such file", path.display());
        }
        Ok(path)
    }

    /// The name field's choice, or the refusal shown in the dialog.
    fn confirm(&mut self) -> Outcome {
        match self.choose() {
            Ok(path) => Outcome::Chosen(path),
            Err(e) => {
                self.error = Some(format!("{e:#}"));
                Outcome::StillOpen
            }
        }
    }

    /// Draws the dialog as a window over the viewer.
    pub fn show(&mut self, ctx: &egui::Context) -> Outcome {
        let mut outcome = Outcome::StillOpen;
        let mut open = true;
        egui::Window::new(self.purpose.title())
            .id(egui::Id::unique("file_dialog"))
            .collapsible(false)
            .resizable(true)
            .default_size([560.0, 440.0])
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .open(&mut open)
            .show(ctx, |ui| {
                ui.label(match self.purpose {
                    Purpose::Open => "A scene (.gltf, .glb), preset, recipe, camera or camera path (.toml), screenshot (.png) or environment (.hdr, .exr).",
                    Purpose::SavePreset => "The AO parameters, as a preset (.toml).",
                    Purpose::SaveScreenshot => "What the 3-D view shows, with its recipe beside it (.png and .toml).",
                });
                ui.horizontal(|ui| {
                    if ui.button("Up").on_hover_text("The parent folder").clicked() {
                        self.up();
                    }
                    let field = ui.add(egui::TextEdit::singleline(&mut self.dir_text).desired_width(f32::INFINITY));
                    if field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                        let typed = PathBuf::from(self.dir_text.trim());
                        self.go_to(&typed);
                    }
                });
                if self.purpose == Purpose::Open && !self.recent.is_empty() {
                    ui.collapsing("Recent files", |ui| {
                        for file in self.recent.clone() {
                            if ui.button(file.display().to_string()).clicked() {
                                outcome = Outcome::Chosen(file);
                            }
                        }
                    });
                }
                let listing_height = (ui.available_height() - 70.0).max(80.0);
                egui::ScrollArea::vertical().max_height(listing_height).auto_shrink([false, false]).show(ui, |ui| {
                    for entry in self.entries.clone() {
                        let label = if entry.is_dir { format!("{}/", entry.name) } else { entry.name.clone() };
                        let selected = !entry.is_dir && self.name == entry.name;
                        let row = ui.selectable_label(selected, label);
                        if entry.is_dir {
                            if row.clicked() {
                                self.enter(&entry.name);
                            }
                        } else if row.double_clicked() {
                            self.name = entry.name.clone();
                            outcome = self.confirm();
                        } else if row.clicked() {
                            self.name = entry.name.clone();
                        }
                    }
                    if self.entries.is_empty() && self.error.is_none() {
                        ui.label(format!("no folders or .{} files here", self.purpose.extensions().join(", .")));
                    }
                });
                if let Some(e) = &self.error {
                    ui.colored_label(egui::Color32::from_rgb(230, 90, 70), e);
                }
                ui.horizontal(|ui| {
                    ui.label("name");
                    let field = ui.add(egui::TextEdit::singleline(&mut self.name).desired_width(320.0));
                    if std::mem::take(&mut self.focus_name) {
                        field.request_focus();
                    }
                    let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    if ui.button(self.purpose.button()).clicked() || entered {
                        outcome = self.confirm();
                    }
                    if ui.button("Cancel").clicked() || ui.input(|i| i.key_pressed(egui::Key::Escape)) {
                        outcome = Outcome::Cancelled;
                    }
                });
            });
        if !open {
            return Outcome::Cancelled;
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::files::scratch::Scratch;

    fn folder(name: &str) -> Scratch {
        let d = Scratch::new(&format!("dialog-{name}"));
        std::fs::create_dir_all(d.join("scenes")).unwrap();
        for f in ["b.glb", "a.toml", "notes.txt", ".hidden.glb", "shot.PNG", "sky.hdr"] {
            std::fs::write(d.join(f), b"x").unwrap();
        }
        d
    }

    #[test]
    fn the_listing_shows_folders_then_the_files_the_dialog_takes() {
        let d = folder("list");
        let open = FileDialog::new(Purpose::Open, &d, "", Vec::new());
        let names: Vec<&str> = open.entries.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["scenes", "a.toml", "b.glb", "shot.PNG", "sky.hdr"]);
        assert!(open.entries[0].is_dir);
        let save = FileDialog::new(Purpose::SavePreset, &d, "", Vec::new());
        assert_eq!(save.entries.iter().map(|e| e.name.as_str()).collect::<Vec<_>>(), ["scenes", "a.toml"]);
    }

    #[test]
    fn navigation_and_bad_folders_keep_the_listing() {
        let d = folder("nav");
        let mut dialog = FileDialog::new(Purpose::Open, &d, "", Vec::new());
        dialog.enter("scenes");
        assert_eq!((dialog.dir.clone(), dialog.entries.len()), (d.join("scenes"), 0));
        dialog.up();
        assert_eq!(dialog.dir, d.path());
        dialog.go_to(&d.join("missing"));
        assert!(dialog.error.as_deref().unwrap().contains("not a folder"));
        assert_eq!((dialog.dir.clone(), dialog.entries.len()), (d.path().to_path_buf(), 5));
    }

    #[test]
    fn the_choice_is_checked_before_it_is_used() {
        let d = folder("choose");
        let mut open = FileDialog::new(Purpose::Open, &d, "b.glb", Vec::new());
        assert_eq!(open.choose().unwrap(), d.join("b.glb"));
        for (name, says) in [("", "type a file name"), ("nothing.glb", "no such file"), ("scenes", "is a folder")] {
            open.name = name.into();
            let e = open.choose().unwrap_err().to_string();
            assert!(e.contains(says), "{name}: {e}");
        }
        // An absolute path in the name field is taken as it is.
        open.name = d.join("sky.hdr").display().to_string();
        assert_eq!(open.choose().unwrap(), d.join("sky.hdr"));
        // Saving: the extension is added, the folder must exist, a folder is refused.
        let mut save = FileDialog::new(Purpose::SaveScreenshot, &d, "view", Vec::new());
        assert_eq!(save.choose().unwrap(), d.join("view.png"));
        save.name = "missing/view.png".into();
        assert!(save.choose().unwrap_err().to_string().contains("no such folder"));
        let preset = FileDialog::new(Purpose::SavePreset, &d, "scenes", Vec::new());
        assert_eq!(preset.choose().unwrap(), d.join("scenes.toml"), "a name without extension gets .toml, even when a folder has it");
        let mut shot = FileDialog::new(Purpose::SaveScreenshot, &d, "scenes.png", Vec::new());
        std::fs::create_dir_all(d.join("scenes.png")).unwrap();
        assert!(shot.choose().unwrap_err().to_string().contains("is a folder"));
        shot.name = "fine.png".into();
        assert_eq!(shot.choose().unwrap(), d.join("fine.png"));
    }
}
