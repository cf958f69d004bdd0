//! The one reader of grid maps, for the woods and the robot's world: rows of
//! one character per cell, blank lines before and after ignored, every row
//! as wide as the first, at most [`MAX_SIDE`] rows and columns. Lines and
//! columns in errors are 1-based (columns counted in characters) and refer
//! to the text as given.
//!
//! ```
//! use host_sim::env::grid::{read, GridError};
//!
//! let wall = |symbol| match symbol {
//!     '#' => Some(true),
//!     '.' => Some(false),
//!     _ => None,
//! };
//! let grid = read("\n#.#\n...\n", "# .", wall).unwrap();
//! assert_eq!((grid.width, grid.height), (3, 2));
//! assert_eq!(grid.place(4), (3, 2), "cell 4 is on line 3, column 2");
//! let error = read("#.\n.x\n", "# .", wall).unwrap_err();
//! assert_eq!(error.to_string(), "line 2, column 2: unknown symbol 'x' (expected # .)");
//! assert!(matches!(read("#.\n.\n", "# .", wall), Err(GridError::RaggedRow { .. })));
//! ```

/// The most rows, and the most columns, a map may have.
pub const MAX_SIDE: usize = 256;

/// The most bytes a map file may have: [`MAX_SIDE`] rows of [`MAX_SIDE`]
/// cells and their line ends, with room for blank lines.
pub const MAX_BYTES: u64 = 2 * (MAX_SIDE as u64 + 2) * MAX_SIDE as u64;

/// Why a grid was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GridError {
    /// A symbol the map kind does not know.
    #[error("line {line}, column {column}: unknown symbol '{}' (expected {expected})", symbol.escape_debug())]
    UnknownSymbol {
        /// Line of the symbol.
        line: usize,
        /// Column of the symbol.
        column: usize,
        /// The symbol.
        symbol: char,
        /// The symbols the map kind knows, for the message.
        expected: String,
    },
    /// A row whose width differs from the first row's.
    #[error("line {line}, column {column}: row is {found} cells wide, expected {expected} (the width of line {first_line})")]
    RaggedRow {
        /// Line of the row.
        line: usize,
        /// First column past the shorter of the two widths.
        column: usize,
        /// Width of the first row.
        expected: usize,
        /// Width of this row.
        found: usize,
        /// Line of the first row.
        first_line: usize,
    },
    /// The text has no row at all.
    #[error("the map has no rows")]
    NoRows,
    /// More than [`MAX_SIDE`] rows or columns.
    #[error("line {line}: the map is larger than {MAX_SIDE} x {MAX_SIDE} cells")]
    TooLarge {
        /// The first line past the limit (or the row that is too wide).
        line: usize,
    },
}

/// A grid read from text: cells row-major, `y * width + x`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid<C> {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The cells, row-major.
    pub cells: Vec<C>,
    /// The text line of the first row (blank lines before it count).
    pub first_line: usize,
}

impl<C> Grid<C> {
    /// The text line and column of cell `index`.
    pub fn place(&self, index: usize) -> (usize, usize) {
        (self.first_line + index / self.width, index % self.width + 1)
    }
}

/// Reads `text`, each symbol becoming a cell through `cell`; a symbol it
/// returns `None` for is refused, naming the `expected` ones.
pub fn read<C>(
    text: &str,
    expected: &str,
    mut cell: impl FnMut(char) -> Option<C>,
) -> Result<Grid<C>, GridError> {
    let lines: Vec<&str> = text.lines().collect();
    let Some(first) = lines.iter().position(|l| !l.trim().is_empty()) else {
        return Err(GridError::NoRows);
    };
    let last = lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .unwrap_or(first);
    let first_line = first + 1;
    if last - first >= MAX_SIDE {
        return Err(GridError::TooLarge {
            line: first_line + MAX_SIDE,
        });
    }
    let mut width = 0;
    let mut cells = Vec::new();
    for (y, row) in lines[first..=last].iter().enumerate() {
        let line = first_line + y;
        if row.chars().nth(MAX_SIDE).is_some() {
            return Err(GridError::TooLarge { line });
        }
        let mut found = 0;
        for (x, symbol) in row.chars().enumerate() {
            let Some(c) = cell(symbol) else {
                return Err(GridError::UnknownSymbol {
                    line,
                    column: x + 1,
                    symbol,
                    expected: expected.to_owned(),
                });
            };
            cells.push(c);
            found += 1;
        }
        if y == 0 {
            width = found;
        } else if found != width {
            return Err(GridError::RaggedRow {
                line,
                column: found.min(width) + 1,
                expected: width,
                found,
                first_line,
            });
        }
    }
    Ok(Grid {
        width,
        height: last - first + 1,
        cells,
        first_line,
    })
}
