//! Writes the FMU archive: `package_fmu <libtraintrack.so> <TrainTrack.fmu>`.
//! modelDescription.xml and documentation come from the same generated sources the binary uses.

use std::io::Write;
use std::path::Path;
use traintrack::traintrack::{DOCUMENTATION_HTML, MODEL_DESCRIPTION_XML, MODEL_IDENTIFIER};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

fn package(library: &Path, fmu: &Path) -> Result<(), String> {
    let binary = std::fs::read(library).map_err(|e| format!("cannot read {}: {e}", library.display()))?;
    if let Some(dir) = fmu.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(fmu).map_err(|e| format!("cannot create {}: {e}", fmu.display()))?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    // FMI: forward slashes, no leading '/' or './'.
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), MODEL_DESCRIPTION_XML.as_bytes()),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), &binary),
        ("documentation/index.html".into(), DOCUMENTATION_HTML.as_bytes()),
    ];
    for (name, content) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| format!("zip entry {name}: {e}"))?;
        zip.write_all(content).map_err(|e| format!("zip entry {name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("cannot finish {}: {e}", fmu.display()))?;
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [library, fmu] = args.as_slice() else {
        eprintln!("usage: package_fmu <path to lib{MODEL_IDENTIFIER}.so> <output .fmu>");
        std::process::exit(2);
    };
    if let Err(message) = package(Path::new(library), Path::new(fmu)) {
        eprintln!("package_fmu: {message}");
        std::process::exit(1);
    }
    println!("wrote {fmu}");
}
