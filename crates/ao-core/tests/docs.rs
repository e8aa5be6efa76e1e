//! `docs/parameters.md` is what the fields' declarations say (`ao_core::params::docs::markdown`). With
//! `AO_WRITE_DOCS=1` the test writes the page instead of failing.

#[test]
fn the_parameters_page_is_written_from_the_declarations() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/parameters.md");
    let want = ao_core::params::docs::markdown();
    if std::env::var_os("AO_WRITE_DOCS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(have == want, "{} is out of date with the declarations; AO_WRITE_DOCS=1 cargo test -p ao-core --test docs rewrites it", path.display());
    // Every field is in it.
    for field in ao_core::Field::ALL {
        assert!(have.contains(&format!("| `{}` |", field.name())), "{field} is missing");
    }
}
