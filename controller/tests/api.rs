//! The embedding contract of the controller's type: it can move to the control loop's thread.

use controller::{Command, Controller, Status};
use generated::{N7Unequal, Paper};

fn assert_send<T: Send>() {}
fn assert_send_sync<T: Send + Sync>() {}

#[test]
fn controller_and_its_outputs_are_send() {
    assert_send::<Controller<Paper, 9, 17, 7>>();
    assert_send::<Controller<&'static Paper, 9, 17, 7>>();
    assert_send::<Controller<N7Unequal, 7, 13, 7>>();
    assert_send_sync::<Command<17>>();
    assert_send_sync::<Status>();
}
