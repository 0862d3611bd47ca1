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

use super::grid::OccupancyGrid;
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
    /// The lower-left pixel's corner `(x, y)`.
    pub origin: [f64; 2],
    /// Whether white means occupied.
    pub negate: bool,
    /// Occupancy above which a pixel is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a pixel is free.
    pub free_thresh: f64,
}

/// Parses map_server's YAML; `file` names it in errors.
pub fn parse_yaml(text: &str, file: &str) -> Result<MapMetadata> {
    let mut image = None;
    let mut resolution = None;
    let mut origin = None;
    let (mut negate, mut occupied_thresh, mut free_thresh) = (false, 0.65, 0.196);
    for (n, raw) in text.lines().enumerate() {
        let at = || format!("line {}", n + 1);
        let line = raw.split('#').next().unwrap_or("").trim();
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
        let value = value.trim().trim_matches(|c| c == '"' || c == '\'');
        let number = |name: &str| -> Result<f64> {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    Error::format(
                        file,
                        at(),
                        format!("{name} must be a number, got {value:?}"),
                    )
                })
        };
        match key.trim() {
            "image" => image = Some(PathBuf::from(value)),
            "resolution" => {
                let r = number("resolution")?;
                if r <= 0.0 {
                    return Err(Error::format(
                        file,
                        at(),
                        format!("resolution must be > 0, got {r}"),
                    ));
                }
                resolution = Some(r);
            }
            "origin" => {
                let inner = value.strip_prefix('[').and_then(|v| v.strip_suffix(']'));
                let parts: Option<Vec<f64>> = inner.map(|v| {
                    v.split(',')
                        .filter_map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
                        .collect()
                });
                match parts.as_deref() {
                    Some([x, y, yaw]) if *yaw == 0.0 => origin = Some([*x, *y]),
                    Some([_, _, yaw]) => {
                        return Err(Error::format(
                            file,
                            at(),
                            format!("origin yaw must be 0 (the world is axis-aligned), got {yaw}"),
                        ))
                    }
                    _ => {
                        return Err(Error::format(
                            file,
                            at(),
                            format!("origin must be [x, y, yaw], got {value:?}"),
                        ))
                    }
                }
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
            "occupied_thresh" => occupied_thresh = number("occupied_thresh")?,
            "free_thresh" => free_thresh = number("free_thresh")?,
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
    let missing = |key: &str| Error::format(file, "end of file", format!("`{key}` is missing"));
    Ok(MapMetadata {
        image: image.ok_or_else(|| missing("image"))?,
        resolution: resolution.ok_or_else(|| missing("resolution"))?,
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
    let width = number("width", 1 << 14)?;
    let height = number("height", 1 << 14)?;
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

/// The grid of an image under `meta`'s thresholds (unknown cells blocked).
pub fn grid_of(pgm: &Pgm, meta: &MapMetadata) -> OccupancyGrid {
    let max = f64::from(pgm.maxval);
    let blocked = pgm
        .pixels
        .iter()
        .map(|&p| {
            let p = f64::from(p);
            let occupancy = if meta.negate {
                p / max
            } else {
                (max - p) / max
            };
            occupancy >= meta.free_thresh // occupied or unknown
        })
        .collect();
    OccupancyGrid::new(pgm.width, pgm.height, meta.resolution, meta.origin, blocked)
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
    Ok(grid_of(&pgm, &meta))
}

/// The scenario of a ROS map with the caller's start and goal.
pub fn from_grid(yaml: &Path, start: Pose, goal: Pose, robot: &Robot) -> Result<Scenario> {
    let grid = read_grid(yaml)?;
    let name = super::file_name(yaml);
    let scenario = super::grid_scenario(
        &grid,
        robot,
        start,
        goal,
        name.clone(),
        format!(
            "ROS occupancy grid {name}: {}x{} cells of {} world units",
            grid.width, grid.height, grid.cell
        ),
    );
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
        let grid = grid_of(&pgm, &meta);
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
}
