//! The two figures over generations: the best individual's gains, and the AE.

use super::axis::Scale;
use super::canvas::palette::{BLUE, BLUISH_GREEN, ORANGE, SKY_BLUE, VERMILLION};
use super::canvas::{font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, TITLE_PX};
use crate::genome::{Channel, Fitness, Genome};
use crate::search::{Generation, Selection};
use plotters::prelude::*;

const SIZE: (u32, u32) = (1200, 540);
const LEGEND_PX: u32 = 40;
/// Opacity of the population's min–max band.
const BAND_ALPHA: f64 = 0.35;

fn channel_caption(channel: Channel, quantity: &str) -> String {
    match channel {
        Channel::Linear => format!("Linear velocity channel{quantity}"),
        Channel::Angular => format!("Angular velocity channel{quantity}"),
    }
}

fn unit(channel: Channel) -> &'static str {
    match channel {
        Channel::Linear => "m/s",
        Channel::Angular => "rad/s",
    }
}

/// The generation axis: 0 (the initial population) to the last, as in `generations.csv`.
fn generation_axis(history: &[Generation]) -> std::ops::Range<i32> {
    let last = i32::try_from(history.len().saturating_sub(1)).unwrap_or(i32::MAX);
    0..last.max(1)
}

/// `params.svg`: the six gains of the best individual after each generation — the genome
/// the run would emit had it stopped there ([`Generation::best`]) — one panel per channel,
/// on a log axis when they span decades.
///
/// # Errors
/// Drawing failed.
pub fn params_svg(history: &[Generation]) -> Result<String, PlotError> {
    let best: Vec<Genome> = history.iter().map(|g| g.best).collect();
    let terms = [
        ("k_p", BLUE),
        ("k_i (per s)", VERMILLION),
        ("k_d (× s)", BLUISH_GREEN),
    ];
    render(SIZE, |root| {
        let root = root.titled(
            "PID gains of the best individual over generations",
            font(TITLE_PX),
        )?;
        let (panels, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        for (area, channel) in panels.split_evenly((1, 2)).iter().zip(Channel::BOTH) {
            let values = best.iter().flat_map(|g| g.triple(channel));
            let scale = Scale::fit(values, true);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    channel_caption(channel, &format!(" (error in {})", unit(channel))),
                    font(CAPTION_PX),
                )
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(72)
                .build_cartesian_2d(generation_axis(history), scale.coord())?;
            chart
                .configure_mesh()
                .x_desc("generation")
                .y_desc(format!("gain (output per unit error{})", scale.suffix()))
                .y_label_formatter(&|v| scale.label(*v))
                .label_style(font(LABEL_PX))
                .axis_desc_style(font(LABEL_PX))
                .light_line_style(TRANSPARENT)
                .draw()?;
            for (i, (_, colour)) in terms.iter().enumerate() {
                let points = best.iter().enumerate().filter_map(|(g, genome)| {
                    let v = *genome.triple(channel).get(i)?;
                    let g = i32::try_from(g).ok()?;
                    v.is_finite().then(|| (g, scale.to_axis(v)))
                });
                chart.draw_series(LineSeries::new(points, colour.stroke_width(2)))?;
            }
        }
        let keys: Vec<(Key, &str)> = terms
            .iter()
            .map(|(name, colour)| (Key::Line(*colour, 2), *name))
            .collect();
        legend_strip(&legend, &keys)
    })
}

/// What one panel of `ae.svg` shows: a channel's AE, or the sum of both.
#[derive(Clone, Copy)]
enum Quantity {
    Channel(Channel),
    Sum,
}

impl Quantity {
    fn of(self, f: &Fitness) -> f32 {
        match self {
            Quantity::Channel(c) => f.of(c),
            Quantity::Sum => f.total(),
        }
    }

    fn caption(self) -> String {
        match self {
            Quantity::Channel(c) => channel_caption(c, ""),
            Quantity::Sum => "Sum of both channels (the score)".to_string(),
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Quantity::Channel(c) => unit(c),
            Quantity::Sum => "m/s + rad/s",
        }
    }
}

/// Min, median and max of `quantity` over one generation's population (finite values
/// only; `None` if there are none).
fn spread(generation: &Generation, quantity: Quantity) -> Option<(f64, f64, f64)> {
    let mut v: Vec<f64> = generation
        .individuals
        .iter()
        .map(|(_, f)| f64::from(quantity.of(f)))
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let (lo, hi) = (*v.first()?, *v.last()?);
    let median = match n % 2 {
        1 => v.get(n / 2).copied()?,
        _ => (v.get(n / 2 - 1)? + v.get(n / 2)?) / 2.0,
    };
    Some((lo, median, hi))
}

/// `ae.svg`: the AE of the individual the run emits after each generation, with the
/// population's min–median–max band of that generation; log axis when it spans decades.
/// Per channel for [`Selection::PerChannel`] (each line is that channel's best so far and
/// never rises); for [`Selection::Total`] a third panel has the sum, the score that never
/// rises, while each channel's line is the emitted genome's own AE.
///
/// # Errors
/// Drawing failed.
pub fn ae_svg(history: &[Generation], selection: Selection) -> Result<String, PlotError> {
    let (quantities, best_label): (Vec<Quantity>, &str) = match selection {
        Selection::PerChannel => (
            Channel::BOTH.map(Quantity::Channel).to_vec(),
            "best AE so far",
        ),
        Selection::Total => (
            vec![
                Quantity::Channel(Channel::Linear),
                Quantity::Channel(Channel::Angular),
                Quantity::Sum,
            ],
            "the emitted individual (lowest sum so far)",
        ),
    };
    render(SIZE, |root| {
        let root = root.titled("AE over generations", font(TITLE_PX))?;
        let (panels, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        let areas = panels.split_evenly((1, quantities.len()));
        for (area, quantity) in areas.iter().zip(quantities.iter().copied()) {
            let spreads: Vec<(i32, (f64, f64, f64))> = history
                .iter()
                .enumerate()
                .filter_map(|(g, gen)| Some((i32::try_from(g).ok()?, spread(gen, quantity)?)))
                .collect();
            let best: Vec<(i32, f64)> = history
                .iter()
                .enumerate()
                .filter_map(|(g, gen)| {
                    let v = f64::from(quantity.of(&gen.best_so_far));
                    Some((i32::try_from(g).ok()?, v)).filter(|_| v.is_finite())
                })
                .collect();
            let values = spreads
                .iter()
                .flat_map(|(_, (a, _, c))| [*a, *c])
                .chain(best.iter().map(|(_, v)| *v));
            let scale = Scale::fit(values, true);
            let mut chart = ChartBuilder::on(area)
                .caption(quantity.caption(), font(CAPTION_PX))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(72)
                .build_cartesian_2d(generation_axis(history), scale.coord())?;
            chart
                .configure_mesh()
                .x_desc("generation")
                .y_desc(format!(
                    "AE, mean |error| ({}{})",
                    quantity.unit(),
                    scale.suffix()
                ))
                .y_label_formatter(&|v| scale.label(*v))
                .label_style(font(LABEL_PX))
                .axis_desc_style(font(LABEL_PX))
                .light_line_style(TRANSPARENT)
                .draw()?;
            // The band: the maxima left to right, then the minima back.
            let band: Vec<(i32, f64)> = spreads
                .iter()
                .map(|(g, (_, _, hi))| (*g, scale.to_axis(*hi)))
                .chain(
                    spreads
                        .iter()
                        .rev()
                        .map(|(g, (lo, _, _))| (*g, scale.to_axis(*lo))),
                )
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(
                band,
                SKY_BLUE.mix(BAND_ALPHA).filled(),
            )))?;
            chart.draw_series(LineSeries::new(
                spreads.iter().map(|(g, (_, m, _))| (*g, scale.to_axis(*m))),
                ORANGE.stroke_width(2),
            ))?;
            chart.draw_series(LineSeries::new(
                best.iter().map(|(g, v)| (*g, scale.to_axis(*v))),
                BLUE.stroke_width(3),
            ))?;
        }
        legend_strip(
            &legend,
            &[
                (Key::Line(BLUE, 3), best_label),
                (Key::Line(ORANGE, 2), "population median"),
                (Key::Band(SKY_BLUE, BAND_ALPHA), "population min–max"),
            ],
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generation(best: [f64; 6], linear: f32, angular: f32) -> Generation {
        let fitness = Fitness { linear, angular };
        Generation {
            individuals: vec![(Genome(best), fitness)],
            best: Genome(best),
            best_so_far: fitness,
        }
    }

    #[test]
    fn a_total_selection_gets_a_third_panel_for_the_sum() {
        let history = vec![
            generation([1.0; 6], 0.5, 0.1),
            generation([2.0; 6], 0.2, 0.3),
            generation([3.0; 6], 0.1, 0.3),
        ];
        let per_channel = ae_svg(&history, Selection::PerChannel).unwrap();
        let total = ae_svg(&history, Selection::Total).unwrap();
        assert!(!per_channel.contains("Sum of both channels"));
        assert!(total.contains("Sum of both channels"));
        assert!(total.contains("the emitted individual"));
    }
}
