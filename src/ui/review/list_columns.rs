//! The log list's columns by need: each column as wide as its widest form needs, and where
//! the table is too narrow, the least useful column gives way first (a shorter form, or
//! none), so that the start time and the profile stay whole as long as there is room.

use ratatui::style::Style;
use ratatui::text::Line;

/// One way to show a column: its header, and each row's text and style.
pub struct Form {
    pub head: String,
    pub cells: Vec<(String, Style)>,
}

impl Form {
    pub fn plain(head: impl Into<String>, cells: impl IntoIterator<Item = String>) -> Form {
        Form {
            head: head.into(),
            cells: cells.into_iter().map(|c| (c, Style::new())).collect(),
        }
    }

    /// The width in cells of its widest text.
    fn width(&self) -> u16 {
        let widest = self.cells.iter().map(|(t, _)| Line::from(t.as_str()).width());
        widest
            .chain([Line::from(self.head.as_str()).width()])
            .max()
            .unwrap_or(0)
            .try_into()
            .unwrap_or(u16::MAX)
    }
}

/// A column: its forms, fullest first; `droppable` if it may go altogether.
pub struct Column {
    pub forms: Vec<Form>,
    pub droppable: bool,
}

/// What the table shows of each column: the form (by index) and its width, or `None`
/// for a column given away.
pub type Choice = Vec<Option<(usize, u16)>>;

/// Fit `columns` into `width` cells with `spacing` between columns: every column starts in
/// its fullest form; while the table is too wide, the next column of `give_way` (least
/// useful first; a column may come more than once) takes its next form, or goes if it has
/// none left and may. What still does not fit is cut by the table.
pub fn fit(columns: &[Column], give_way: &[usize], width: u16, spacing: u16) -> Choice {
    let mut choice: Choice = columns
        .iter()
        .map(|c| c.forms.first().map(|f| (0, f.width())))
        .collect();
    let total = |choice: &Choice| {
        let shown: Vec<u16> = choice.iter().flatten().map(|&(_, w)| w).collect();
        let gaps = shown.len().saturating_sub(1) as u32 * u32::from(spacing);
        shown.iter().map(|&w| u32::from(w)).sum::<u32>() + gaps
    };
    for &i in give_way {
        if total(&choice) <= u32::from(width) {
            break;
        }
        let (Some(col), Some(Some((form, _)))) = (columns.get(i), choice.get(i).copied()) else {
            continue;
        };
        choice[i] = match col.forms.get(form + 1) {
            Some(next) => Some((form + 1, next.width())),
            None if col.droppable => None,
            None => Some((form, col.forms[form].width())),
        };
    }
    choice
}

#[cfg(test)]
mod tests {
    use super::*;

    fn col(forms: &[(&str, &str)], droppable: bool) -> Column {
        Column {
            forms: forms
                .iter()
                .map(|(h, c)| Form::plain(*h, [c.to_string()]))
                .collect(),
            droppable,
        }
    }

    #[test]
    fn everything_whole_when_there_is_room() {
        let cols = [
            col(&[("start", "2026-06-12 17:05:01Z")], false),
            col(&[("profile", "paper-s1")], false),
        ];
        assert_eq!(fit(&cols, &[0, 1], 29, 1), vec![Some((0, 20)), Some((0, 8))]);
    }

    #[test]
    fn the_least_useful_gives_way_first_and_in_order() {
        let cols = [
            col(
                &[("start", "2026-06-12 17:05:01Z"), ("start", "06-12 17:05")],
                false,
            ),
            col(&[("profile", "paper-s1")], false),
            col(&[("file", "20260612T170501Z-paper-s1-saac.mcap")], true),
        ];
        // File first, and nothing else while that is enough.
        assert_eq!(
            fit(&cols, &[2, 0], 29, 1),
            vec![Some((0, 20)), Some((0, 8)), None]
        );
        // Then the start's short form.
        assert_eq!(
            fit(&cols, &[2, 0], 25, 1),
            vec![Some((1, 11)), Some((0, 8)), None]
        );
        // A column that may not go keeps its last form; the table cuts what remains.
        assert_eq!(
            fit(&cols, &[2, 0, 0, 1], 5, 1),
            vec![Some((1, 11)), Some((0, 8)), None]
        );
    }
}
