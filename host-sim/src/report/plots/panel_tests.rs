//! Tests of the panels: the embedded font, the leg-switch lines and the legend corner.

use super::*;

#[test]
fn leg_switches_are_drawn_as_vertical_lines() {
    // Grey pixels of a 600 x 400 time panel with a flat line, with and without a switch
    // at t = 50 s (and one outside the range, which draws nothing).
    let grey_pixels = |switches: &[f64]| -> Result<usize> {
        ensure_font()?;
        let (w, h) = (600_u32, 400_u32);
        let mut buffer = vec![255_u8; 3 * (w * h) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            let line = Line::solid("a", C_BLUE, vec![(0.0, 0.0), (100.0, 0.0)]);
            Panel {
                x_range: Some(0.0..100.0),
                y_range: Some(-1.0..1.0),
                ..Panel::time(switches, vec![line])
            }
            .draw(&root)?;
            root.present()?;
        }
        Ok(buffer
            .chunks(3)
            .filter(|px| px == &[C_GREY.0, C_GREY.1, C_GREY.2])
            .count())
    };
    let without = grey_pixels(&[]).unwrap();
    let with = grey_pixels(&[50.0, 150.0]).unwrap();
    // The plot area is about 280 px high; dashes 6 on, 4 off cover 60 % of it.
    assert!(with > without + 120, "{with} vs {without}");
    assert!(with < without + 400, "{with} vs {without}");
}

#[test]
fn embedded_font_draws_text_with_greek_and_degree_signs() {
    // Dark pixels of a label drawn into a white buffer; with no usable font plotters
    // fails or draws nothing.
    let dark_pixels = |text: &str| -> Result<usize> {
        ensure_font()?;
        let (w, h) = (240_u32, 60_u32);
        let mut buffer = vec![255_u8; 3 * (w * h) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            root.draw(&Text::new(text, (5, 10), (FONT, 28).into_font()))?;
            root.present()?;
        }
        Ok(buffer
            .chunks(3)
            .filter(|px| px.iter().all(|&c| c < 128))
            .count())
    };
    let greek = dark_pixels("θ_LOS ψ_d δ_S 20°").unwrap();
    assert!(greek > 200, "only {greek} dark pixels");
    // A longer string covers more pixels: glyphs are really drawn, not a fixed box.
    let short = dark_pixels("θ").unwrap();
    assert!(short > 10 && short * 3 < greek, "{short} vs {greek}");
    assert_eq!(dark_pixels("").unwrap(), 0);
}

#[test]
fn legend_goes_to_the_emptiest_corner() {
    let x = 0.0..100.0;
    let y = 0.0..10.0;
    let panel = |points: Vec<(f64, f64)>| Panel::new(vec![Line::solid("a", C_BLUE, points)]);
    let plot_px = (1000.0, 300.0);
    // A two-point line along the top edge: the upper corners are inked, so lower right.
    let top = panel(vec![(0.0, 9.9), (100.0, 9.9)]);
    assert_eq!(
        top.legend_corner(&x, &y, plot_px),
        SeriesLabelPosition::LowerRight
    );
    // A decay from the upper left to the lower right: upper right is free.
    let decay = panel(
        (0..=100)
            .map(|i| (f64::from(i), 10.0 * (-f64::from(i) / 10.0).exp()))
            .collect(),
    );
    assert_eq!(
        decay.legend_corner(&x, &y, plot_px),
        SeriesLabelPosition::UpperRight
    );
    // A rise from the lower left to a plateau at the top: lower right is free.
    let rise = panel(
        (0..=100)
            .map(|i| (f64::from(i), 9.9 * (1.0 - (-f64::from(i) / 5.0).exp())))
            .collect(),
    );
    assert_eq!(
        rise.legend_corner(&x, &y, plot_px),
        SeriesLabelPosition::LowerRight
    );
}
