//! The two figures over generations: the best individual's gains, and the AE.

use super::axis::Scale;
use super::canvas::palette::{BLUE, BLUISH_GREEN, ORANGE, SKY_BLUE, VERMILLION};
use super::canvas::{font, legend_strip, render, Key, PlotError, CAPTION_PX, LABEL_PX, TITLE_PX};
use crate::genome::{Channel, Genome};
use crate::search::Generation;
use plotters::prelude::*;

const SIZE: (u32, u32) = (1200, 540);
const LEGEND_PX: u32 = 40;
/// Opacity of the population's min–max band.
const BAND_ALPHA: f64 = 0.35;

/// The best individual after each generation: per channel, the gains with the lowest AE
/// of that channel so far (earliest on a tie), the same per-channel choice that gives
/// `best_so_far` and the run's `best`.
pub fn best_gains_per_generation(history: &[Generation]) -> Vec<Genome> {
    let mut best: [Option<(f32, [f64; 3])>; 2] = [None, None];
    let mut out = Vec::with_capacity(history.len());
    for generation in history {
        for (genome, fitness) in &generation.individuals {
            for (slot, channel) in best.iter_mut().zip(Channel::BOTH) {
                let ae = fitness.of(channel);
                let better = match slot {
                    Some((b, _)) => ae < *b,
                    None => !ae.is_nan(),
                };
                if better {
                    *slot = Some((ae, genome.triple(channel)));
                }
            }
        }
        let fallback = generation
            .individuals
            .first()
            .map_or(Genome([0.0; 6]), |(g, _)| *g);
        let mut genome = fallback;
        for (slot, channel) in best.iter().zip(Channel::BOTH) {
            if let Some((_, triple)) = slot {
                genome = genome.with_triple(channel, *triple);
            }
        }
        out.push(genome);
    }
    out
}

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

/// `params.svg`: the six gains of the best individual (see
/// [`best_gains_per_generation`]) over generations, one panel per channel, on a log axis
/// when they span decades.
///
/// # Errors
/// Drawing failed.
pub fn params_svg(history: &[Generation]) -> Result<String, PlotError> {
    let best = best_gains_per_generation(history);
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

/// Min, median and max of the channel's AE over one generation's population (finite
/// values only; `None` if there are none).
fn spread(generation: &Generation, channel: Channel) -> Option<(f64, f64, f64)> {
    let mut v: Vec<f64> = generation
        .individuals
        .iter()
        .map(|(_, f)| f64::from(f.of(channel)))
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

/// `ae.svg`: per channel, the best AE so far after each generation, with the
/// population's min–median–max band of that generation; log axis when it spans decades.
///
/// # Errors
/// Drawing failed.
pub fn ae_svg(history: &[Generation]) -> Result<String, PlotError> {
    render(SIZE, |root| {
        let root = root.titled("AE over generations", font(TITLE_PX))?;
        let (panels, legend) = root.split_vertically(root.dim_in_pixel().1 - LEGEND_PX);
        for (area, channel) in panels.split_evenly((1, 2)).iter().zip(Channel::BOTH) {
            let spreads: Vec<(i32, (f64, f64, f64))> = history
                .iter()
                .enumerate()
                .filter_map(|(g, gen)| Some((i32::try_from(g).ok()?, spread(gen, channel)?)))
                .collect();
            let best: Vec<(i32, f64)> = history
                .iter()
                .enumerate()
                .filter_map(|(g, gen)| {
                    let v = f64::from(gen.best_so_far.of(channel));
                    Some((i32::try_from(g).ok()?, v)).filter(|_| v.is_finite())
                })
                .collect();
            let values = spreads
                .iter()
                .flat_map(|(_, (a, _, c))| [*a, *c])
                .chain(best.iter().map(|(_, v)| *v));
            let scale = Scale::fit(values, true);
            let mut chart = ChartBuilder::on(area)
                .caption(channel_caption(channel, ""), font(CAPTION_PX))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(72)
                .build_cartesian_2d(generation_axis(history), scale.coord())?;
            chart
                .configure_mesh()
                .x_desc("generation")
                .y_desc(format!(
                    "AE, mean |error| ({}{})",
                    unit(channel),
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
                (Key::Line(BLUE, 3), "best AE so far"),
                (Key::Line(ORANGE, 2), "population median"),
                (Key::Band(SKY_BLUE, BAND_ALPHA), "population min–max"),
            ],
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::genome::Fitness;

    fn individual(genes: [f64; 6], linear: f32, angular: f32) -> (Genome, Fitness) {
        (Genome(genes), Fitness { linear, angular })
    }

    #[test]
    fn the_best_individual_takes_each_channel_from_its_own_best_so_far() {
        let best_so_far = Fitness {
            linear: 0.0,
            angular: 0.0,
        };
        let history = vec![
            Generation {
                individuals: vec![
                    individual([1.0, 1.0, 1.0, 2.0, 2.0, 2.0], 0.5, 0.1),
                    individual([3.0, 3.0, 3.0, 4.0, 4.0, 4.0], 0.2, 0.9),
                ],
                best_so_far,
            },
            Generation {
                // Worse on both channels: the best stays.
                individuals: vec![individual([5.0; 6], 0.3, 0.2)],
                best_so_far,
            },
        ];
        let best = best_gains_per_generation(&history);
        assert_eq!(best[0].0, [3.0, 3.0, 3.0, 2.0, 2.0, 2.0]);
        assert_eq!(best[1], best[0]);
    }
}
