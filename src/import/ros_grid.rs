//! ROS occupancy grids as map_server writes them: an image (PGM, binary `P5` or text `P2`)
//! and a YAML file with `image`, `resolution` (world units a pixel), `origin` (`[x, y,
//! yaw]`, the pose of the lower-left pixel), `negate`, `occupied_thresh` and `free_thresh`.
//!
//! A pixel of value `p` (of `maxval`) has occupancy `(maxval - p) / maxval` (`p / maxval`
//! with `negate: 1`), map_server's trinary rule: above `occupied_thresh` it is occupied,
//! below `free_thresh` free, in between unknown. Unknown cells are blocked here: a planner
//! that certifies clearance must not drive where nobody looked. Only the flat `key: value`
//! YAML map_server writes is read (one key a line, `#` comments, `origin` as a flow list);
//! a rotated map (`yaw` not 0) is refused, since the world is axis-aligned.

use std::path::{Path, PathBuf};

use super::grid::{check_cell, check_size, OccupancyGrid, MAX_GRID_SIDE};
use super::read_text;
use crate::scenario::{Pose, Robot, Scenario};
use crate::{Error, Result};

/// What the YAML file says.
#[derive(Debug, Clone, PartialEq)]
pub struct MapMetadata {
    /// The image, relative to the YAML file's folder unless absolute.
    pub image: PathBuf,
    /// World units a pixel.
    pub resolution: f64,
    /// The line of `resolution` (from 1), named when it does not fit the image's size.
    pub resolution_line: usize,
    /// The lower-left pixel's corner `(x, y)`.
    pub origin: [f64; 2],
    /// Whether white means occupied.
    pub negate: bool,
    /// Occupancy above which a pixel is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a pixel is free.
    pub free_thresh: f64,
}

/// A line without its YAML comment: `#` begins one at the start of the line or after
/// whitespace, outside quotes (`image: "map#2.pgm"` keeps its `#`).
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    let mut before = ' ';
    for (i, c) in line.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => quote = Some(c),
            None if c == '#' && before.is_whitespace() => return &line[..i],
            None => {}
        }
        before = c;
    }
    line
}

/// A scalar's text: a quoted one without its quotes, a plain one as it is; `Err` for a
/// quote that is not closed at the value's end.
fn scalar(value: &str) -> Result<&str, String> {
    for q in ['"', '\''] {
        if let Some(rest) = value.strip_prefix(q) {
            return rest
                .strip_suffix(q)
                .filter(|inner| !inner.contains(q))
                .ok_or_else(|| format!("a value opened with {q} must end with it, got {value:?}"));
        }
    }
    Ok(value)
}

/// Parses map_server's YAML; `file` names it in errors. Each key may be given once; the
/// thresholds must satisfy `0 <= free_thresh <= occupied_thresh <= 1` (map_server's
/// trinary rule reads them as occupancies).
pub fn parse_yaml(text: &str, file: &str) -> Result<MapMetadata> {
    let mut image = None;
    let mut resolution = None;
    let mut origin = None;
    let (mut negate, mut occupied_thresh, mut free_thresh) = (false, 0.65, 0.196);
    let mut seen: Vec<(String, usize)> = Vec::new();
    let mut thresh_line = [0usize; 2]; // occupied, free; 0: the default
    for (n, raw) in text.lines().enumerate() {
        let at = || format!("line {}", n + 1);
        let line = strip_comment(raw.trim_end_matches('\r')).trim();
        if line.is_empty() {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(Error::format(
                file,
                at(),
                format!("expected `key: value`, got {raw:?}"),
            ));
        };
        let key = key.trim();
        if let Some((_, first)) = seen.iter().find(|(k, _)| k == key) {
            return Err(Error::format(
                file,
                at(),
                format!("{key} is given twice (first on line {first})"),
            ));
        }
        seen.push((key.to_string(), n + 1));
        let value = scalar(value.trim()).map_err(|message| Error::format(file, at(), message))?;
        let number = |name: &str, text: &str| -> Result<f64> {
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::format(file, at(), format!("{name} must be a number, got {text:?}"))
                })
        };
        match key {
            "image" if value.is_empty() => {
                return Err(Error::format(
                    file,
                    at(),
                    "image must name a file, got \"\"",
                ))
            }
            "image" => image = Some(PathBuf::from(value)),
            "resolution" => {
                let r = number("resolution", value)?;
                if r <= 0.0 {
                    return Err(Error::format(
                        file,
                        at(),
                        format!("resolution must be > 0, got {r}"),
                    ));
                }
                resolution = Some((r, n + 1));
            }
            "origin" => {
                let inner = value.strip_prefix('[').and_then(|v| v.strip_suffix(']'));
                let Some(inner) = inner else {
                    return Err(Error::format(
                        file,
                        at(),
                        format!("origin must be [x, y, yaw], got {value:?}"),
                    ));
                };
                let parts: Vec<&str> = inner.split(',').collect();
                if parts.len() != 3 {
                    return Err(Error::format(
                        file,
                        at(),
                        format!(
                            "origin must be [x, y, yaw] (3 numbers), got {} entries in {value:?}",
                            parts.len()
                        ),
                    ));
                }
                let mut xyz = [0.0; 3];
                for (k, (name, part)) in ["origin x", "origin y", "origin yaw"]
                    .iter()
                    .zip(&parts)
                    .enumerate()
                {
                    xyz[k] = number(name, part)?;
                }
                if xyz[2] != 0.0 {
                    return Err(Error::format(
                        file,
                        at(),
                        format!(
                            "origin yaw must be 0 (the world is axis-aligned), got {}",
                            xyz[2]
                        ),
                    ));
                }
                origin = Some([xyz[0], xyz[1]]);
            }
            "negate" => {
                negate = match value {
                    "0" | "false" => false,
                    "1" | "true" => true,
                    _ => {
                        return Err(Error::format(
                            file,
                            at(),
                            format!("negate must be 0 or 1, got {value:?}"),
                        ))
                    }
                }
            }
            "occupied_thresh" | "free_thresh" => {
                let t = number(key, value)?;
                if !(0.0..=1.0).contains(&t) {
                    return Err(Error::format(
                        file,
                        at(),
                        format!("{key} must be in [0, 1] (an occupancy), got {t}"),
                    ));
                }
                if key == "occupied_thresh" {
                    (occupied_thresh, thresh_line[0]) = (t, n + 1);
                } else {
                    (free_thresh, thresh_line[1]) = (t, n + 1);
                }
            }
            "mode" if value != "trinary" => {
                return Err(Error::format(
                    file,
                    at(),
                    format!("only mode trinary is read, got {value:?}"),
                ))
            }
            _ => {} // other keys (mode: trinary) change nothing here
        }
    }
    if free_thresh > occupied_thresh {
        // name the later of the two lines (the default's line is none)
        let line = thresh_line[0].max(thresh_line[1]);
        let at = if line == 0 {
            "end of file".to_string()
        } else {
            format!("line {line}")
        };
        return Err(Error::format(
            file,
            at,
            format!(
                "free_thresh must be <= occupied_thresh, got free_thresh {free_thresh} and \
                 occupied_thresh {occupied_thresh}"
            ),
        ));
    }
    let missing = |key: &str| Error::format(file, "end of file", format!("`{key}` is missing"));
    let (resolution, resolution_line) = resolution.ok_or_else(|| missing("resolution"))?;
    Ok(MapMetadata {
        image: image.ok_or_else(|| missing("image"))?,
        resolution,
        resolution_line,
        origin: origin.ok_or_else(|| missing("origin"))?,
        negate,
        occupied_thresh,
        free_thresh,
    })
}

/// A greyscale image: its size, the largest value, the pixels top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct Pgm {
    /// Pixels a row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The white value.
    pub maxval: u16,
    /// Row-major, top row first.
    pub pixels: Vec<u16>,
}

/// Parses a PGM, binary (`P5`) or text (`P2`); `file` names it in errors.
pub fn parse_pgm(bytes: &[u8], file: &str) -> Result<Pgm> {
    let mut pos = 0;
    // header tokens, skipping whitespace and `#` comments
    let mut token = |what: &str| -> Result<String> {
        loop {
            while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            if pos < bytes.len() && bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
                continue;
            }
            break;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos {
            return Err(Error::format(file, "header", format!("{what} is missing")));
        }
        Ok(String::from_utf8_lossy(&bytes[start..pos]).into_owned())
    };
    let magic = token("the magic number")?;
    if magic != "P5" && magic != "P2" {
        return Err(Error::format(
            file,
            "header",
            format!("expected a PGM (P5 or P2), got {magic:?}"),
        ));
    }
    let mut number = |what: &str, max: usize| -> Result<usize> {
        let t = token(what)?;
        t.parse::<usize>()
            .ok()
            .filter(|&v| v >= 1 && v <= max)
            .ok_or_else(|| {
                Error::format(
                    file,
                    "header",
                    format!("{what} must be in 1..={max}, got {t:?}"),
                )
            })
    };
    let width = number("width", MAX_GRID_SIDE)?;
    let height = number("height", MAX_GRID_SIDE)?;
    check_size(width, height).map_err(|message| Error::format(file, "header", message))?;
    let maxval = number("maxval", 65535)? as u16;
    let n = width * height;
    let pixels: Vec<u16> = if magic == "P5" {
        let start = pos + 1; // one whitespace byte after maxval
        let wide = maxval > 255;
        let need = n * if wide { 2 } else { 1 };
        let data = bytes.get(start..start + need).ok_or_else(|| {
            Error::format(
                file,
                "pixels",
                format!(
                    "expected {need} bytes of pixels, got {}",
                    bytes.len().saturating_sub(start)
                ),
            )
        })?;
        if wide {
            data.chunks(2)
                .map(|c| u16::from_be_bytes([c[0], c[1]]))
                .collect()
        } else {
            data.iter().map(|&b| u16::from(b)).collect()
        }
    } else {
        let text = String::from_utf8_lossy(&bytes[pos..]);
        let values: Vec<&str> = text.split_whitespace().collect();
        if values.len() < n {
            return Err(Error::format(
                file,
                "pixels",
                format!("expected {n} pixel values, got {}", values.len()),
            ));
        }
        values[..n]
            .iter()
            .enumerate()
            .map(|(i, v)| {
                v.parse::<u16>()
                    .ok()
                    .filter(|&p| p <= maxval)
                    .ok_or_else(|| {
                        Error::format(
                            file,
                            format!("pixel {i} (row {}, column {})", i / width, i % width),
                            format!("must be a whole number <= {maxval}, got {v:?}"),
                        )
                    })
            })
            .collect::<Result<_>>()?
    };
    if pixels.iter().any(|&p| p > maxval) {
        return Err(Error::format(
            file,
            "pixels",
            format!("a value is above maxval {maxval}"),
        ));
    }
    Ok(Pgm {
        width,
        height,
        maxval,
        pixels,
    })
}

/// What map_server's trinary rule makes of a pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Occupancy {
    /// Occupancy above `occupied_thresh`.
    Occupied,
    /// Occupancy below `free_thresh`.
    Free,
    /// In between: nobody looked.
    Unknown,
}

/// The trinary class of pixel `p` of an image with white `maxval` under `meta`.
pub fn occupancy(p: u16, maxval: u16, meta: &MapMetadata) -> Occupancy {
    let (p, max) = (f64::from(p), f64::from(maxval));
    let occupancy = if meta.negate {
        p / max
    } else {
        (max - p) / max
    };
    if occupancy > meta.occupied_thresh {
        Occupancy::Occupied
    } else if occupancy < meta.free_thresh {
        Occupancy::Free
    } else {
        Occupancy::Unknown
    }
}

/// The grid of an image under `meta`'s thresholds: occupied and unknown cells blocked.
/// `Err` states the rule `resolution` breaks for this image's size at this origin
/// ([`check_cell`]).
pub fn grid_of(pgm: &Pgm, meta: &MapMetadata) -> Result<OccupancyGrid, String> {
    check_cell(meta.resolution, meta.origin, pgm.width, pgm.height)?;
    let blocked = pgm
        .pixels
        .iter()
        .map(|&p| occupancy(p, pgm.maxval, meta) != Occupancy::Free)
        .collect();
    Ok(OccupancyGrid::new(
        pgm.width,
        pgm.height,
        meta.resolution,
        meta.origin,
        blocked,
    ))
}

/// Reads the YAML at `yaml` and its image into a grid.
pub fn read_grid(yaml: &Path) -> Result<OccupancyGrid> {
    let file = yaml.display().to_string();
    let meta = parse_yaml(&read_text(yaml)?, &file)?;
    let image = match meta.image.is_absolute() {
        true => meta.image.clone(),
        false => yaml.parent().unwrap_or(Path::new(".")).join(&meta.image),
    };
    let bytes = std::fs::read(&image).map_err(|source| Error::Io {
        path: image.display().to_string(),
        source,
    })?;
    let pgm = parse_pgm(&bytes, &image.display().to_string())?;
    grid_of(&pgm, &meta).map_err(|message| {
        Error::format(
            &file,
            format!("line {}", meta.resolution_line),
            format!("resolution {message}"),
        )
    })
}

/// The scenario of a ROS map with the caller's start and goal.
pub fn from_grid(yaml: &Path, start: Pose, goal: Pose, robot: &Robot) -> Result<Scenario> {
    let grid = read_grid(yaml)?;
    let name = super::file_name(yaml);
    let scenario = super::grid_scenario(
        &yaml.display().to_string(),
        &grid,
        robot,
        start,
        goal,
        name.clone(),
        format!(
            "ROS occupancy grid {name}: {}x{} cells of {} world units",
            grid.width, grid.height, grid.cell
        ),
    )?;
    scenario.validate()?;
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trinary_thresholds_and_unknown_cells() {
        let meta = parse_yaml(
            "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n\
             occupied_thresh: 0.65\nfree_thresh: 0.196\n",
            "m.yaml",
        )
        .unwrap();
        // white free, black occupied, grey (205, map_server's unknown) blocked too
        let pgm = parse_pgm(b"P2\n# a comment\n3 1\n255\n254 0 205\n", "m.pgm").unwrap();
        let grid = grid_of(&pgm, &meta).unwrap();
        assert!(!grid.is_blocked(0, 0) && grid.is_blocked(1, 0) && grid.is_blocked(2, 0));
        assert_eq!(grid.cell_center(0, 0), [-0.75, 2.25]);
        let binary = parse_pgm(b"P5 3 1 255\n\xfe\x00\xcd", "m.pgm").unwrap();
        assert_eq!(binary.pixels, pgm.pixels);
    }

    #[test]
    fn bad_files_name_the_line_or_part() {
        let e = parse_yaml("image: m.pgm\nresolution: -1\n", "m.yaml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.yaml: line 2: resolution must be > 0, got -1"
        );
        let e = parse_yaml(
            "image: m.pgm\nresolution: 1\norigin: [0, 0, 0.5]\n",
            "m.yaml",
        );
        assert!(e
            .unwrap_err()
            .to_string()
            .contains("line 3: origin yaw must be 0"));
        let e = parse_pgm(b"P5 3 2 255\n\x00\x00", "m.pgm").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.pgm: pixels: expected 6 bytes of pixels, got 2"
        );
    }

    const YAML: &str = "image: m.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n";

    #[test]
    fn comments_and_quotes_are_read_as_yaml_reads_them() {
        let meta = parse_yaml(
            "image: \"map #2.pgm\"  # the image\nresolution: 0.5 #m\norigin: [0, 0, 0]\n",
            "m.yaml",
        )
        .unwrap();
        assert_eq!(meta.image, PathBuf::from("map #2.pgm"));
        assert_eq!(
            parse_yaml("image: a#b.pgm\nresolution: 1\norigin: [0, 0, 0]\n", "m")
                .unwrap()
                .image,
            PathBuf::from("a#b.pgm")
        );
        let e = parse_yaml("image: \"m.pgm\nresolution: 1\n", "m.yaml").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("m.yaml: line 1: a value opened with"),
            "{e}"
        );
        let e = parse_yaml(&format!("{YAML}resolution: 2\n"), "m.yaml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.yaml: line 4: resolution is given twice (first on line 2)"
        );
    }

    #[test]
    fn an_origin_is_three_numbers_each_read() {
        for (origin, want) in [
            ("[1, x, 2, 0]", "4 entries"),
            ("[1, x, 0]", "origin y must be a number, got \" x\""),
            ("[1, 2]", "2 entries"),
            ("[1, nan, 0]", "origin y must be a number"),
        ] {
            let text = YAML.replace("[-1.0, 2.0, 0.0]", origin);
            let e = parse_yaml(&text, "m.yaml").unwrap_err().to_string();
            assert!(
                e.starts_with("m.yaml: line 3: ") && e.contains(want),
                "{origin}: {e}"
            );
        }
    }

    #[test]
    fn the_thresholds_are_checked_against_each_other() {
        let e = parse_yaml(&format!("{YAML}free_thresh: 1.5\n"), "m.yaml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.yaml: line 4: free_thresh must be in [0, 1] (an occupancy), got 1.5"
        );
        let text = format!("{YAML}occupied_thresh: 0.3\nfree_thresh: 0.6\n");
        let e = parse_yaml(&text, "m.yaml").unwrap_err().to_string();
        assert!(
            e.starts_with("m.yaml: line 5: free_thresh must be <= occupied_thresh"),
            "{e}"
        );
        // occupied_thresh is read: a pixel above it is occupied, between the two unknown
        let meta = parse_yaml(&format!("{YAML}occupied_thresh: 0.9\n"), "m").unwrap();
        assert_eq!(occupancy(0, 255, &meta), Occupancy::Occupied);
        assert_eq!(occupancy(128, 255, &meta), Occupancy::Unknown);
        assert_eq!(occupancy(254, 255, &meta), Occupancy::Free);
    }

    #[test]
    fn a_declared_size_and_resolution_are_checked_before_the_pixels() {
        let e = parse_pgm(b"P5 16384 16384 255\n", "m.pgm")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.pgm: header: a 16384 x 16384 map has"),
            "{e}"
        );
        let meta = parse_yaml(&YAML.replace("0.5", "1e-300"), "m.yaml").unwrap();
        let pgm = parse_pgm(b"P2 2 1 255\n0 255\n", "m.pgm").unwrap();
        assert!(grid_of(&pgm, &meta)
            .unwrap_err()
            .starts_with("must be at least"));
        let meta = parse_yaml(&YAML.replace("-1.0", "1e300"), "m.yaml").unwrap();
        assert!(grid_of(&pgm, &meta)
            .unwrap_err()
            .starts_with("must keep the map's"));
    }
}
