pub mod slider_box;
