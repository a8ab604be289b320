//! What every figure shares: the error type, the bundled font, the SVG canvas, the
//! palette, text sizes and the legend strip.

use crate::outputs::atomic::OutputError;
use plotters::prelude::*;
use std::sync::OnceLock;

/// Why a figure could not be made: drawing failed, or the file could not be written.
#[derive(Debug)]
pub enum PlotError {
    /// plotters refused to draw (the message is its own).
    Draw(String),
    /// The bundled font could not be loaded.
    Font,
    /// Writing the file failed.
    Output(OutputError),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Draw(message) => write!(f, "cannot draw a figure: {message}"),
            PlotError::Font => f.write_str("cannot load the bundled font DejaVuSans.ttf"),
            PlotError::Output(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for PlotError {}

impl From<OutputError> for PlotError {
    fn from(e: OutputError) -> Self {
        PlotError::Output(e)
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Draw(e.to_string())
    }
}

/// The font family every text of the figures uses.
const FAMILY: &str = "sans-serif";

/// Registers the bundled DejaVu Sans as [`FAMILY`], once per process.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
        plotters::style::register_font(FAMILY, FontStyle::Normal, bytes).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Renders a `width` × `height` px figure: `draw` gets the white canvas; the SVG text is
/// returned.
pub(super) fn render<F>(size: (u32, u32), draw: F) -> Result<String, PlotError>
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), PlotError>,
{
    ensure_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(svg)
}

/// The Okabe–Ito palette (Okabe & Ito 2008, "Color Universal Design").
pub(super) mod palette {
    use plotters::style::RGBColor;
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    pub const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
    pub const BLUISH_GREEN: RGBColor = RGBColor(0, 158, 115);
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    pub const REDDISH_PURPLE: RGBColor = RGBColor(204, 121, 167);
}

/// Text sizes, px.
pub(super) const TITLE_PX: u32 = 22;
pub(super) const CAPTION_PX: u32 = 17;
pub(super) const LABEL_PX: u32 = 14;
pub(super) const NOTE_PX: u32 = 13;

pub(super) fn font(px: u32) -> TextStyle<'static> {
    (FAMILY, px).into_font().color(&palette::BLACK)
}

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
pub(super) enum Key {
    /// A line of the colour and width.
    Line(RGBColor, u32),
    /// A filled box of the colour and opacity.
    Band(RGBColor, f64),
    /// A filled triangle marker.
    Marker(RGBColor),
}

/// A row of legend entries centred in `area`, so no legend covers data.
pub(super) fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(Key, &str)],
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let style = font(LABEL_PX);
    let widths: Vec<i32> = entries
        .iter()
        .map(|(_, text)| {
            area.estimate_text_size(text, &style)
                .map_or(8 * text.len() as i32, |(w, _)| w as i32)
        })
        .collect();
    const KEY_PX: i32 = 28;
    const GAP_PX: i32 = 26;
    let total: i32 = widths.iter().map(|w| KEY_PX + 6 + w).sum::<i32>()
        + GAP_PX * (entries.len() as i32 - 1).max(0);
    let (w, h) = area.dim_in_pixel();
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    for ((key, text), tw) in entries.iter().zip(widths) {
        match *key {
            Key::Line(c, width) => area.draw(&PathElement::new(
                vec![(x, y), (x + KEY_PX, y)],
                c.stroke_width(width),
            ))?,
            Key::Band(c, alpha) => area.draw(&Rectangle::new(
                [(x, y - 7), (x + KEY_PX, y + 7)],
                c.mix(alpha).filled(),
            ))?,
            Key::Marker(c) => {
                area.draw(&TriangleMarker::new((x + KEY_PX / 2, y), 6, c.filled()))?
            }
        }
        area.draw(&Text::new(
            text.to_string(),
            (x + KEY_PX + 6, y),
            style.pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))?;
        x += KEY_PX + 6 + tw + GAP_PX;
    }
    Ok(())
}
