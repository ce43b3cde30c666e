/* fbbench-true: a C program that does nothing, whose start is fbbench --startup's baseline. */
int main(void) {
    return 0;
}
